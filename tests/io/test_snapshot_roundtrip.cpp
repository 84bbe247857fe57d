// Collective snapshot write -> serial read, run at 1 and 2 ranks (ctest io_snapshot_np1/np2).
// Every rank builds the same global particle set, keeps its share, and rank 0 checks the file.
#include "io_test_util.hpp"
#include "segdem/version.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <thread>

namespace segdem {
namespace {

using test::same_bits;
using test::synthetic;

// Global particles [0, n) with k owned by owner(k); three ghosts after the owned range that must
// never reach the file.
Particles share(const Comm& comm, std::int64_t n, const std::function<int(std::int64_t)>& owner,
                int frame = 0) {
  Particles p;
  for (std::int64_t k = 0; k < n; ++k)
    if (owner(k) == comm.rank()) test::push(p, synthetic(k, frame));
  p.n_owned = p.size();
  for (std::int64_t g = 0; g < 3; ++g) test::push(p, synthetic(500000 + g, frame));
  return p;
}

// Rank 0 reads `path` and checks every value bitwise against the global set; the others wait.
void check_file(const Comm& comm, const std::string& path, std::int64_t n,
                const std::function<int(std::int64_t)>& owner, const SnapshotMeta& meta,
                bool forces) {
  if (comm.is_root()) {
    const SnapshotData s = read_snapshot(path);
    ASSERT_EQ(s.size(), std::size_t(n));
    EXPECT_EQ(s.n, n);
    EXPECT_EQ(s.format_version, kSnapshotFormatVersion);
    EXPECT_EQ(s.segdem_version, kVersion);
    EXPECT_EQ(s.git_sha, kGitSha);
    EXPECT_EQ(s.meta.step, meta.step);
    EXPECT_TRUE(same_bits(s.meta.time, meta.time));
    EXPECT_EQ(s.meta.n_ranks, comm.size());
    EXPECT_EQ(s.meta.deck_text, meta.deck_text);
    EXPECT_EQ(s.meta.deck_sha256, meta.deck_sha256);
    EXPECT_EQ(s.meta.species_names, meta.species_names);
    EXPECT_TRUE(same_bits(s.meta.box_lo, meta.box_lo));
    EXPECT_TRUE(same_bits(s.meta.box_hi, meta.box_hi));
    auto obs = meta.observables;
    std::sort(obs.begin(), obs.end());
    EXPECT_EQ(s.meta.observables, obs);
    EXPECT_EQ(s.has_forces, forces);

    // File order is rank order; within a rank, the owned order.
    std::vector<std::int64_t> expected_order;
    for (int r = 0; r < comm.size(); ++r)
      for (std::int64_t k = 0; k < n; ++k)
        if (owner(k) == r) expected_order.push_back(k);
    std::map<ParticleId, std::size_t> slot;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const test::Synthetic e = synthetic(expected_order[j]);
      EXPECT_EQ(s.id[j], e.id) << "file order is not rank order at row " << j;
      slot[s.id[j]] = j;
    }
    ASSERT_EQ(slot.size(), s.size()) << "duplicate ids in the file";
    for (std::int64_t k = 0; k < n; ++k) { // sorted by id through the map
      const test::Synthetic e = synthetic(k);
      ASSERT_TRUE(slot.count(e.id)) << "particle " << e.id << " missing";
      const std::size_t j = slot[e.id];
      EXPECT_EQ(s.species[j], e.species);
      EXPECT_TRUE(same_bits(s.radius[j], e.radius));
      EXPECT_TRUE(same_bits(s.position[j], e.x)) << "position of " << e.id;
      EXPECT_TRUE(same_bits(s.velocity[j], e.v)) << "velocity of " << e.id;
      EXPECT_TRUE(same_bits(s.omega[j], e.w)) << "omega of " << e.id;
      EXPECT_EQ(s.coordination[j], e.contacts);
      EXPECT_EQ(s.owner_rank[j], owner(k));
      if (forces) {
        EXPECT_TRUE(same_bits(s.force[j], e.f)) << "force of " << e.id;
        EXPECT_TRUE(same_bits(s.torque[j], e.t)) << "torque of " << e.id;
      }
    }
  }
  comm.barrier();
}

void round_trip(const std::string& tag, std::int64_t n,
                const std::function<int(std::int64_t)>& owner, bool forces) {
  const Comm comm;
  const std::string dir = test::scratch_dir(comm, tag);
  const std::string path = dir + "/" + snapshot_file_name(42);
  const SnapshotMeta meta = test::sample_meta(4200, 0.042);
  write_snapshot(comm, path, share(comm, n, owner), meta, SnapshotOptions{forces});
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  check_file(comm, path, n, owner, meta, forces);
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

TEST(SnapshotRoundTrip, UnevenSplit) {
  const int size = Comm().size();
  round_trip(
      "uneven", 101, [size](std::int64_t k) { return int((k * k + 3 * k) % size); }, false);
}

TEST(SnapshotRoundTrip, LastRankEmptyWithForces) {
  // Ranks 0 .. size-2 share the particles and the last rank has none (at one rank, rank 0 has
  // them all; the np3 run has both a split and an empty rank).
  const int size = Comm().size();
  const int sharing = std::max(1, size - 1);
  round_trip(
      "empty-rank", 64, [sharing](std::int64_t k) { return int(k % sharing); }, true);
}

TEST(SnapshotRoundTrip, NoParticlesAnywhere) {
  round_trip(
      "no-particles", 0, [](std::int64_t) { return 0; }, true);
}

TEST(SnapshotRoundTrip, StalePartIsReplacedAndFinalAppearsComplete) {
  const Comm comm;
  const std::string dir = test::scratch_dir(comm, "part");
  const std::string path = dir + "/" + snapshot_file_name(7);
  if (comm.is_root()) { // leftovers of a killed run: a garbage .part and an older snapshot
    std::ofstream(path + ".part") << "half a file";
  }
  comm.barrier();
  const auto owner = [&](std::int64_t k) { return int(k % comm.size()); };
  write_snapshot(comm, path, share(comm, 10, owner), test::sample_meta(1, 0.5));
  write_snapshot(comm, path, share(comm, 20, owner), test::sample_meta(2, 1.0));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  check_file(comm, path, 20, owner, test::sample_meta(2, 1.0), false);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), snapshot_file_name(7)) << "stray file " << e.path();
  comm.barrier();
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

// Watches the directory from a second thread on rank 0 while the ranks write: the final name
// must never exist while the .part file does (it appears by the rename, after the close).
TEST(SnapshotRoundTrip, FinalNameAppearsOnlyByRename) {
  const Comm comm;
  const std::string dir = test::scratch_dir(comm, "watch");
  const std::string path = dir + "/" + snapshot_file_name(3);
  std::atomic<bool> done{false};
  std::atomic<int> part_only{0}, both{0};
  std::thread watcher;
  if (comm.is_root())
    watcher = std::thread([&] {
      while (!done) {
        // Final name first: the .part name exists only before the rename, so seeing it after
        // the final name means both existed at once.
        const bool final = std::filesystem::exists(path);
        const bool part = std::filesystem::exists(path + ".part");
        if (part && final) ++both;
        if (part && !final) ++part_only;
      }
    });
  const auto owner = [&](std::int64_t k) { return int(k % comm.size()); };
  write_snapshot(comm, path, share(comm, 20000, owner), test::sample_meta(3, 0.3));
  done = true;
  if (watcher.joinable()) watcher.join();
  EXPECT_EQ(both.load(), 0) << "the final file existed beside the .part file";
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  comm.barrier(); // every rank has looked before rank 0 removes the directory
  if (comm.is_root()) {
    std::printf("watcher saw the .part file alone %d times\n", part_only.load());
    std::filesystem::remove_all(dir);
  }
}

TEST(SnapshotRoundTrip, FailedWriteLeavesNoFinalFile) {
  const Comm comm;
  const std::string dir = test::scratch_dir(comm, "fail");
  const std::string path = dir + "/missing-subdir/" + snapshot_file_name(1);
  const auto owner = [&](std::int64_t k) { return int(k % comm.size()); };
  EXPECT_THROW(write_snapshot(comm, path, share(comm, 5, owner), test::sample_meta(1, 0.1)),
               std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path));
  SnapshotMeta bad = test::sample_meta(1, 0.1);
  bad.observables.push_back({"a/b", 1.0});
  const std::string ok_dir_path = dir + "/" + snapshot_file_name(1);
  try {
    write_snapshot(comm, ok_dir_path, share(comm, 5, owner), bad);
    ADD_FAILURE() << "an observable name with '/' was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a/b"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(ok_dir_path));
  EXPECT_FALSE(std::filesystem::exists(ok_dir_path + ".part"));
  comm.barrier();
  if (comm.is_root()) std::filesystem::remove_all(dir);
}

} // namespace
} // namespace segdem
