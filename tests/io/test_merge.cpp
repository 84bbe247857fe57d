// segdem-merge: round trip against the snapshot values, padding, integrity errors, --skip-bad,
// output protection and the executable's exit codes.
#include "io_test_util.hpp"
#include "merge.hpp"
#include "segdem/io/h5_file.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <sys/wait.h>

namespace segdem {
namespace {

using test::same_bits;
using test::synthetic;

// One synthetic snapshot: the global particle indices k it holds.
struct Frame {
  std::int64_t step;
  double time;
  std::vector<std::int64_t> ks;
};

class Merge : public ::testing::Test {
protected:
  void SetUp() override { dir_ = test::scratch_dir(self_, "merge"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const Frame& f, int frame_no, SnapshotMeta meta = {}, bool forces = true) {
    Particles p;
    for (std::int64_t k : f.ks) test::push(p, synthetic(k, frame_no, true));
    p.n_owned = p.size();
    if (meta.deck_text.empty()) meta = test::sample_meta(f.step, f.time);
    meta.step = f.step;
    meta.time = f.time;
    const std::string path = dir_ + "/" + snapshot_file_name(frame_no);
    write_snapshot(self_, path, p, meta, SnapshotOptions{forces});
    return path;
  }

  // Snapshot 0 of particles 0, 1 and 2, spoiled by `spoil` before it is written.
  template <class Spoil>
  std::string write_spoiled(Spoil spoil) {
    Particles p;
    for (std::int64_t k : {0, 1, 2}) test::push(p, synthetic(k, 0, true));
    p.n_owned = p.size();
    spoil(p);
    const std::string path = dir_ + "/" + snapshot_file_name(0);
    write_snapshot(self_, path, p, test::sample_meta(5, 0.5), SnapshotOptions{true});
    return path;
  }

  // Four snapshots with a growing count; particle 3 leaves before the last one.
  std::vector<Frame> growing() {
    std::vector<Frame> frames;
    const int counts[] = {5, 9, 14, 20};
    for (int t = 0; t < 4; ++t) {
      Frame f{1000 * t + 7, 0.25 * t + 0.1, {}};
      for (int k = counts[t] - 1; k >= 0; --k) // reverse order: the merge must sort
        if (!(t == 3 && k == 3)) f.ks.push_back(k);
      frames.push_back(f);
    }
    for (std::size_t t = 0; t < frames.size(); ++t) write(frames[t], int(t));
    return frames;
  }

  merge::MergeReport run(bool skip_bad = false, bool overwrite = false) {
    warnings_.str("");
    return merge::merge_run({dir_, "", skip_bad, overwrite}, warnings_);
  }

  std::string error_of(bool skip_bad = false) {
    try {
      run(skip_bad);
    } catch (const merge::MergeError& e) {
      return e.what();
    }
    return "";
  }

  Comm self_{MPI_COMM_SELF};
  std::string dir_;
  std::ostringstream warnings_;
};

TEST_F(Merge, EveryValueEqualsTheSnapshotValue) {
  const std::vector<Frame> frames = growing();
  const merge::MergeReport r = run();
  EXPECT_EQ(r.snapshots, 4u);
  EXPECT_EQ(r.particles, 20u);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/run.xdmf"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/run.h5.part"));

  h5::Object f = h5::open_read(dir_ + "/run.h5");
  EXPECT_EQ(h5::read_attr_string(f, "format"), "segdem-run");
  EXPECT_EQ(h5::read_attr_string(f, "deck_sha256"), test::sample_meta(0, 0).deck_sha256);
  const auto ids = h5::read_all<std::int64_t>(h5::open_dataset(f, "particles/all/id"));
  const auto species = h5::read_all<std::int32_t>(h5::open_dataset(f, "particles/all/species"));
  const auto radius = h5::read_all<double>(h5::open_dataset(f, "particles/all/radius"));
  ASSERT_EQ(ids.size(), 20u);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  std::map<ParticleId, std::int64_t> k_of; // id -> global index k
  for (std::int64_t k = 0; k < 20; ++k) k_of[synthetic(k, 0, true).id] = k;
  for (std::size_t j = 0; j < ids.size(); ++j) {
    ASSERT_TRUE(k_of.count(ids[j]));
    EXPECT_EQ(species[j], synthetic(k_of[ids[j]], 0, true).species);
    EXPECT_TRUE(same_bits(radius[j], synthetic(k_of[ids[j]], 0, true).radius));
  }
  const auto steps = h5::read_all<std::int64_t>(h5::open_dataset(f, "particles/all/velocity/step"));
  const auto times = h5::read_all<double>(h5::open_dataset(f, "particles/all/omega/time"));
  const auto pos =
      h5::read_all<double>(h5::open_dataset(f, "particles/all/position/value"), {4, 20, 3});
  const auto vel = h5::read_all<double>(h5::open_dataset(f, "particles/all/velocity/value"));
  const auto force = h5::read_all<double>(h5::open_dataset(f, "particles/all/force/value"));
  const auto coord =
      h5::read_all<std::int32_t>(h5::open_dataset(f, "particles/all/coordination/value"), {4, 20});
  const auto ke = h5::read_all<double>(h5::open_dataset(f, "observables/kinetic_energy/value"));
  for (std::size_t t = 0; t < 4; ++t) {
    EXPECT_EQ(steps[t], frames[t].step);
    EXPECT_TRUE(same_bits(times[t], frames[t].time));
    EXPECT_TRUE(same_bits(ke[t], 1.5 + double(frames[t].step)));
    const std::set<std::int64_t> present(frames[t].ks.begin(), frames[t].ks.end());
    for (std::size_t j = 0; j < 20; ++j) {
      const std::int64_t k = k_of[ids[j]];
      const test::Synthetic e = synthetic(k, int(t), true);
      const std::size_t at = (t * 20 + j) * 3;
      if (present.count(k)) {
        EXPECT_TRUE(same_bits(Vec3(pos[at], pos[at + 1], pos[at + 2]), e.x)) << t << " " << k;
        EXPECT_TRUE(same_bits(Vec3(vel[at], vel[at + 1], vel[at + 2]), e.v)) << t << " " << k;
        EXPECT_TRUE(same_bits(Vec3(force[at], force[at + 1], force[at + 2]), e.f));
        EXPECT_EQ(coord[t * 20 + j], e.contacts);
      } else { // not inserted yet, or gone: padding
        for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(pos[at + c])) << t << " " << k;
        EXPECT_EQ(coord[t * 20 + j], merge::kFillInt);
      }
    }
  }
  // The padding is also the datasets' fill value.
  h5::Object value = h5::open_dataset(f, "particles/all/position/value");
  h5::Handle dcpl(H5Dget_create_plist(value.id()), H5Pclose);
  double fill = 0;
  ASSERT_GE(H5Pget_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &fill), 0);
  EXPECT_TRUE(std::isnan(fill));
}

TEST_F(Merge, TruncatedSnapshotIsNamed) {
  growing();
  const std::string bad = dir_ + "/" + snapshot_file_name(2);
  std::filesystem::resize_file(bad, std::filesystem::file_size(bad) / 2);
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + bad + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/run.h5"));
}

TEST_F(Merge, DuplicateIdIsNamed) {
  const std::string bad = write({5, 0.5, {0, 1, 2, 1}}, 0);
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + bad + "': particle id " + std::to_string(synthetic(1, 0, true).id) +
                     " appears more than once"),
            std::string::npos)
      << msg;
}

// NaN means "absent" in the merged file: a NaN in a snapshot is refused, not merged into one.
TEST_F(Merge, NonFiniteValueIsNamed) {
  const std::string path =
      write_spoiled([](Particles& p) { p.v[1].y() = std::numeric_limits<double>::quiet_NaN(); });
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + path + "' /particles/all/velocity row 1 (id " +
                     std::to_string(synthetic(1, 0, true).id) + "): not finite"),
            std::string::npos)
      << msg;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/run.h5"));
}

// A position outside the domain box is refused too: a run stops before it writes one.
TEST_F(Merge, PositionOutsideTheBoxIsNamed) {
  const std::string path =
      write_spoiled([](Particles& p) { p.x[2].z() = 5.0; }); // the sample box ends at z = 1.5
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + path + "' /particles/all/position row 2 (id " +
                     std::to_string(synthetic(2, 0, true).id) + "): z = 5"),
            std::string::npos)
      << msg;
}

TEST_F(Merge, ForeignDeckIsNamed) {
  growing();
  SnapshotMeta other = test::sample_meta(0, 0);
  other.deck_text += "# another run\n";
  other.deck_sha256 = sha256_hex(other.deck_text);
  const std::string bad = write({9000, 9.0, {0, 1}}, 9, other);
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + bad + "': deck_sha256"), std::string::npos) << msg;
}

TEST_F(Merge, TimeMustIncreaseAndIdentitiesMustAgree) {
  write({10, 1.0, {0, 1}}, 0);
  const std::string late = write({20, 0.5, {0, 1}}, 1);
  EXPECT_NE(error_of().find("'" + late + "': time"), std::string::npos) << error_of();
  std::filesystem::remove(late);
  Particles p;
  test::push(p, synthetic(0, 0, true));
  p.radius[0] *= 2; // the same id with another radius
  p.n_owned = 1;
  const std::string changed = dir_ + "/" + snapshot_file_name(5);
  write_snapshot(self_, changed, p, test::sample_meta(50, 5.0));
  const std::string msg = error_of();
  EXPECT_NE(msg.find("'" + changed + "': particle " + std::to_string(synthetic(0, 0, true).id)),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("radius"), std::string::npos) << msg;
}

TEST_F(Merge, SkipBadWarnsAndContinues) {
  growing();
  const std::string truncated = dir_ + "/" + snapshot_file_name(1);
  std::filesystem::resize_file(truncated, 1000);
  const std::string duplicate = write({2500, 0.6, {0, 0}}, 5);
  SnapshotMeta other = test::sample_meta(0, 0);
  other.deck_sha256 = sha256_hex("another deck");
  const std::string foreign = write({9000, 9.0, {0, 1}}, 9, other);
  std::ofstream(dir_ + "/" + snapshot_file_name(10) + ".part") << "being written";

  const merge::MergeReport r = run(/*skip_bad=*/true);
  EXPECT_EQ(r.snapshots, 3u);
  EXPECT_EQ(r.skipped.size(), 3u);
  const std::string w = warnings_.str();
  for (const std::string& bad : {truncated, duplicate, foreign})
    EXPECT_NE(w.find("warning: skipping snapshot: '" + bad + "'"), std::string::npos) << w;
  EXPECT_NE(w.find("ignoring incomplete snapshot"), std::string::npos) << w;
  h5::Object f = h5::open_read(dir_ + "/run.h5");
  EXPECT_EQ(h5::dims(h5::open_dataset(f, "particles/all/position/value")),
            (std::vector<hsize_t>{3, 20, 3}));
}

TEST_F(Merge, NeverOverwritesUnlessAsked) {
  growing();
  run();
  const std::string msg = error_of();
  EXPECT_NE(msg.find("run.h5' already exists (use --overwrite"), std::string::npos) << msg;
  EXPECT_NO_THROW(run(false, /*overwrite=*/true));
}

TEST_F(Merge, MixedForcesAreLeftOutWithAWarning) {
  write({1, 0.1, {0, 1}}, 0, {}, true);
  write({2, 0.2, {0, 1, 2}}, 1, {}, false);
  run();
  EXPECT_NE(warnings_.str().find("force and torque are left out"), std::string::npos);
  h5::Object f = h5::open_read(dir_ + "/run.h5");
  EXPECT_FALSE(h5::exists(f, "particles/all/force"));
}

TEST_F(Merge, EmptyOrMissingDirectory) {
  EXPECT_NE(error_of().find("no snapshots"), std::string::npos);
  const std::string missing = dir_ + "/nowhere";
  try {
    std::ostringstream w;
    merge::merge_run({missing, "", false, false}, w);
    ADD_FAILURE() << "no error for a missing directory";
  } catch (const merge::MergeError& e) {
    EXPECT_NE(std::string(e.what()).find("'" + missing + "' is not a directory"),
              std::string::npos);
  }
}

int run_exe(const std::string& args, const std::string& err_file) {
  const int status = std::system(
      (std::string(SEGDEM_MERGE_EXE) + " " + args + " > /dev/null 2> '" + err_file + "'").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(Merge, ExecutableExitCodes) {
  const std::string err = dir_ + "/stderr.txt";
  EXPECT_EQ(run_exe("'" + dir_ + "/nowhere'", err), 2);
  EXPECT_EQ(slurp(err).rfind("error: ", 0), 0u) << slurp(err);
  EXPECT_EQ(run_exe("--no-such-flag '" + dir_ + "'", err), 2);
  EXPECT_EQ(slurp(err).rfind("error: ", 0), 0u) << slurp(err);
  EXPECT_EQ(run_exe("--help", err), 0);
  EXPECT_EQ(run_exe("--version", err), 0);
  EXPECT_EQ(slurp(err).find("error"), std::string::npos) << slurp(err);
  growing();
  // A write failure is 4, as for segdem run and check; nothing is left behind.
  EXPECT_EQ(run_exe("'" + dir_ + "' -o '" + dir_ + "/no/such/dir/out.h5'", err), 4) << slurp(err);
  EXPECT_EQ(slurp(err).rfind("error: ", 0), 0u) << slurp(err);
  EXPECT_EQ(run_exe("'" + dir_ + "' -o '" + dir_ + "/out.h5'", err), 0) << slurp(err);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/out.xdmf"));
  EXPECT_EQ(run_exe("'" + dir_ + "' -o '" + dir_ + "/out.h5'", err), 2);
  EXPECT_NE(slurp(err).find("already exists"), std::string::npos);
}

} // namespace
} // namespace segdem
