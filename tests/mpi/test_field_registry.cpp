// The particle-field registry (particle_fields.hpp) end to end: every registered field gets a
// distinctive value per particle (a function of its id, the field and the frame), and must come
// through bit for bit
//   - migration (particles start on rank id % n_ranks, most of them in cells owned elsewhere),
//     with their contact-history records still aligned;
//   - the halo build (a ghost holds the owner's ghosted fields, blank ones elsewhere);
//   - a checkpoint written collectively and read back, serially (read_checkpoint) and in parallel
//     as --resume reads it (CheckpointReader: each rank gets the particles of its cells under a map
//     unlike the writer's, with their records; a damaged row is reported by every rank exactly as
//     the serial check reports it);
//   - snapshots (read back column by column) and segdem-merge's trajectory file.
// Plus the registry itself: it covers every std::vector member of Particles, once each, and the
// storage operations (resize, permute, move_slot) move every field.
// Can fail by a field missing from a packed record, a record read with the wrong width or order,
// a file column written from or read into the wrong member, or a member added to Particles without
// its registry line. Runs on 1 to 3 ranks.
#include "merge.hpp"
#include "segdem/io/checkpoint.hpp"
#include "segdem/io/h5_file.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/parallel/halo.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/particle_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace segdem;
namespace fs = std::filesystem;

namespace {

constexpr ParticleId kN = 240; // particles in the box

// Registry index of a field name.
std::size_t field_index(std::string_view name) {
  for (std::size_t k = 0; k < kParticleFieldCount; ++k)
    if (kParticleFieldInfo[k].name == name) return k;
  ADD_FAILURE() << "no field " << name;
  return 0;
}

// A point of the unit box, spread over all cells, from the id alone.
Vec3 position_of(ParticleId id) {
  const auto u = [&](int a, int b) { return (double((id * a + b) % 997) + 0.5) / 997.0; };
  return Vec3(u(37, 11), u(53, 5), u(71, 3));
}

// The distinctive value of field k of particle id in frame `frame` (fields that are constant
// per particle ignore the frame).
template <class T>
T distinct(ParticleId id, std::size_t k, int frame) {
  if (kParticleFieldInfo[k].has(kPerParticle)) frame = 0;
  const double base = double(id * 131 + ParticleId(k) * 17 + frame * 7);
  if constexpr (std::is_same_v<T, Vec3>)
    return Vec3(base * 0.1234567, -base * 1.5e-3 - 0.25, base * 3.25e4 + 1.0 / 3.0);
  else if constexpr (std::is_same_v<T, double>)
    return base * 0.7654321 + 1.0 / 7.0;
  else
    return T(id * 1000 + ParticleId(k) * 10 + frame);
}

// Gives slot i of p the distinctive values of particle id (its real id and a position in the box).
void set_distinct(Particles& p, std::size_t i, ParticleId id, int frame) {
  std::size_t k = 0;
  for_each_field(p, [&](const FieldInfo& f, auto& column) {
    using T = typename std::remove_cvref_t<decltype(column)>::value_type;
    column[i] = distinct<T>(id, k++, frame);
    (void)f;
  });
  p.id[i] = id;
  p.x[i] = position_of(id);
}

// One particle holding the expected values.
Particles expected(ParticleId id, int frame) {
  Particles e;
  e.resize(1);
  set_distinct(e, 0, id, frame);
  return e;
}

template <class T>
const char* raw(const T& v) {
  return reinterpret_cast<const char*>(field_bytes(v));
}

// Differences between slot i of p and particle id's expected values: fields with every flag in
// `flags` must equal them bitwise, the others must be blank (when `others_blank`).
std::string compare(const Particles& p, std::size_t i, unsigned flags, int frame,
                    bool others_blank) {
  const ParticleId id = p.id[i];
  const Particles e = expected(id, frame);
  std::ostringstream bad;
  for_each_field([&](const auto& entry) {
    const FieldInfo& f = entry.info;
    const auto& got = (p.*(entry.member))[i];
    if (f.has(flags)) {
      if (std::memcmp(raw(got), raw((e.*(entry.member))[0]), f.bytes()) != 0)
        bad << "particle " << id << " field " << f.name << " differs; ";
    } else if (others_blank) {
      const auto blank = std::remove_cvref_t<decltype(entry)>::blank();
      if (std::memcmp(raw(got), raw(blank), f.bytes()) != 0)
        bad << "particle " << id << " field " << f.name << " is not blank; ";
    }
  });
  return bad.str();
}

HistoryRecord history(ParticleId id, int h) {
  HistoryRecord r{};
  r.owner = id;
  r.partner = id + 1000 + h;
  r.element = h;
  for (int c = 0; c < kMaxHistory; ++c) r.value[c] = double(id) + 0.5 * h + 0.25 * c;
  return r;
}

struct MigratedCloud {
  Comm comm;
  CellGrid grid{Vec3::Zero(), Vec3::Ones(), 0.1};
  Decomposition dec = Decomposition::horizontal_slabs(grid, comm.size());
  Particles p;
  ParticleRecords records;

  // Particle id starts on rank id % n_ranks, with id % 3 history records; then migrates.
  explicit MigratedCloud(int frame = 0) {
    for (ParticleId id = comm.rank(); id < kN; id += comm.size()) {
      const std::size_t i = p.size();
      p.resize(i + 1);
      set_distinct(p, i, id, frame);
      for (int h = 0; h < int(id % 3); ++h) records.records.push_back(history(id, h));
      records.offset.push_back(std::int32_t(records.records.size()));
    }
    p.n_owned = p.size();
    moved = migrate(comm, dec, p, records);
  }
  std::size_t moved = 0;
};

CheckpointHeader registry_header(const Comm& comm, std::int64_t expected = kN) {
  CheckpointHeader h;
  h.step = 7;
  h.dt = 1e-5;
  h.time = 7e-5;
  h.next_id = kN;
  h.expected = expected;
  h.n_ranks = comm.size();
  h.deck_text = "# registry test";
  h.deck_sha256 = "0";
  h.feed.fed_volume = {0.0, 0.0};
  return h;
}

// Species values of the distinctive particles are large: no species limit in these tests.
constexpr int kAnySpecies = 1 << 30;

// Differences between the records a rank got and those of its particles (id % 3 of them,
// history(id, 0), history(id, 1), ... in this order), and records of particles not here.
std::string compare_records(const Particles& p, const std::vector<HistoryRecord>& got) {
  std::map<ParticleId, std::vector<HistoryRecord>> by_owner;
  for (const HistoryRecord& r : got) by_owner[r.owner].push_back(r);
  std::ostringstream bad;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const ParticleId id = p.id[i];
    const auto it = by_owner.find(id);
    const std::size_t n = it == by_owner.end() ? 0 : it->second.size();
    if (n != std::size_t(id % 3)) bad << "particle " << id << " has " << n << " records; ";
    for (std::size_t h = 0; h < n && h < std::size_t(id % 3); ++h) {
      const HistoryRecord want = history(id, int(h)), &r = it->second[h];
      if (r.partner != want.partner || r.element != want.element ||
          std::memcmp(r.value, want.value, sizeof want.value) != 0)
        bad << "particle " << id << " record " << h << " differs; ";
    }
    if (it != by_owner.end()) by_owner.erase(it);
  }
  for (const auto& [id, recs] : by_owner)
    bad << recs.size() << " records of particle " << id << ", which is not here; ";
  return bad.str();
}

fs::path test_dir(const Comm& comm) {
  const fs::path dir = fs::current_path() / ("field_registry_np" + std::to_string(comm.size()));
  comm.barrier(); // no rank still reads the previous test's files
  if (comm.is_root()) {
    fs::remove_all(dir);
    fs::create_directories(dir / "snaps");
  }
  comm.barrier();
  return dir;
}

} // namespace

TEST(FieldRegistry, CoversEveryMemberOnce) {
  // sizeof: checked at compile time in particle_fields.hpp; here: no member registered twice, and
  // every registered member is a distinct array of Particles.
  Particles p;
  std::set<const void*> members;
  std::set<std::string_view> names, snapshot_names;
  for_each_field(p, [&](const FieldInfo& f, auto& column) {
    EXPECT_TRUE(members.insert(&column).second) << f.name << " is registered twice";
    EXPECT_TRUE(names.insert(f.name).second) << "name " << f.name << " is used twice";
    if (f.has(kSnapshotted))
      EXPECT_TRUE(snapshot_names.insert(f.snapshot_name).second) << f.snapshot_name;
    EXPECT_TRUE(f.components == 1 || f.components == 3) << f.name;
    if (f.has(kForcesOnly)) EXPECT_TRUE(f.has(kSnapshotted)) << f.name;
    EXPECT_TRUE(f.has(kMigrated)) << f.name << ": a field a migrating particle loses";
  });
  EXPECT_EQ(members.size(), kParticleFieldCount);
  EXPECT_EQ(sizeof(Particles),
            kParticleFieldCount * sizeof(std::vector<double>) + sizeof(std::size_t));
  std::size_t all = 0;
  for (const FieldInfo& f : kParticleFieldInfo) all += f.bytes();
  EXPECT_EQ(packed_bytes(kMigrated), all);
  // The file layouts: the snapshot columns keep today's names and order.
  std::vector<std::string> cols;
  for (const SnapshotColumn& c : snapshot_columns()) cols.push_back(c.name);
  EXPECT_EQ(cols,
            (std::vector<std::string>{"id", "species", "radius", "position", "velocity", "omega",
                                      "coordination", "owner_rank", "force", "torque"}));
}

TEST(FieldRegistry, StorageOperationsMoveEveryField) {
  Particles p;
  p.resize(5);
  for (std::size_t i = 0; i < 5; ++i) set_distinct(p, i, ParticleId(10 + i), 0);
  p.n_owned = 5;
  p.permute({4, 2, 0, 1, 3});
  const std::vector<ParticleId> order{14, 12, 10, 11, 13};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(p.id[i], order[i]);
    EXPECT_EQ(compare(p, i, 0, 0, false), "");
  }
  p.move_slot(3, 0);
  EXPECT_EQ(p.id[0], 11);
  EXPECT_EQ(compare(p, 0, 0, 0, false), "");
  p.resize(7); // new slots blank
  p.id[6] = 0;
  EXPECT_TRUE(p.x[6].isZero() && p.f[6].isZero() && p.contacts[6] == 0 && p.mass[6] == 0);
  EXPECT_GT(p.bytes(), 7 * packed_bytes(kMigrated) - 1);
}

TEST(FieldRegistry, MigrationCarriesEveryField) {
  MigratedCloud s;
  const Comm& comm = s.comm;
  std::string bad;
  for (std::size_t i = 0; i < s.p.n_owned; ++i) {
    bad += compare(s.p, i, kMigrated, 0, true);
    if (s.dec.owner(s.grid.index(s.grid.coords(s.p.x[i]))) != comm.rank())
      bad += "particle " + std::to_string(s.p.id[i]) + " is not in a cell of its rank; ";
    const ParticleId id = s.p.id[i];
    const auto lo = std::size_t(s.records.offset[i]), hi = std::size_t(s.records.offset[i + 1]);
    if (hi - lo != std::size_t(id % 3)) bad += "particle " + std::to_string(id) + " history; ";
    for (std::size_t q = lo; q < hi && q - lo < std::size_t(id % 3); ++q) {
      const HistoryRecord want = history(id, int(q - lo));
      const HistoryRecord& got = s.records.records[q];
      if (got.owner != want.owner || got.partner != want.partner || got.element != want.element ||
          std::memcmp(got.value, want.value, sizeof want.value) != 0)
        bad += "particle " + std::to_string(id) + " history record differs; ";
    }
  }
  EXPECT_EQ(bad, "");
  EXPECT_EQ(comm.sum(std::int64_t(s.p.n_owned)), kN);
  if (comm.size() > 1) EXPECT_GT(comm.sum(std::int64_t(s.moved)), kN / 4);
}

TEST(FieldRegistry, HaloBuildCopiesGhostedFields) {
  MigratedCloud s;
  Halo halo(s.dec, s.comm.rank(), GhostFields{true, true, true});
  halo.rebuild(s.comm, s.dec, s.p);
  std::string bad;
  for (std::size_t i = 0; i < s.p.n_owned; ++i) bad += compare(s.p, i, kMigrated, 0, true);
  for (std::size_t i = s.p.n_owned; i < s.p.size(); ++i) bad += compare(s.p, i, kGhosted, 0, true);
  EXPECT_EQ(bad, "");
  if (s.comm.size() > 1) EXPECT_GT(s.comm.sum(std::int64_t(s.p.n_ghost())), 0);
}

TEST(FieldRegistry, CheckpointRoundTripKeepsEveryCheckpointedField) {
  MigratedCloud s;
  const fs::path dir = test_dir(s.comm);
  CheckpointHeader h;
  h.step = 7;
  h.dt = 1e-5;
  h.time = 7e-5;
  h.next_id = kN;
  h.expected = kN;
  h.n_ranks = s.comm.size();
  h.deck_text = "# registry test";
  h.deck_sha256 = "0";
  h.feed.fed_volume = {0.0, 0.0};
  const std::string path = (dir / "checkpoint_a.h5").string();
  write_checkpoint(s.comm, path, s.p, s.records.records, h);
  const CheckpointData c = read_checkpoint(path);
  ASSERT_EQ(c.particles.size(), std::size_t(kN));
  std::string bad;
  std::set<ParticleId> ids;
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    ids.insert(c.particles.id[i]);
    bad += compare(c.particles, i, kCheckpointed, 0, false);
    if (std::memcmp(c.particles.x_rebuild[i].data(), c.particles.x[i].data(), 24) != 0)
      bad += "x_rebuild is not the position; ";
  }
  EXPECT_EQ(bad, "");
  EXPECT_EQ(ids.size(), std::size_t(kN));
  EXPECT_EQ(c.records.size(), std::size_t(kN / 3 * 3)); // 0 + 1 + 2 per three ids
}

TEST(FieldRegistry, ParallelCheckpointReadGivesEachRankItsOwnParticles) {
  MigratedCloud s;
  const Comm& comm = s.comm;
  const fs::path dir = test_dir(comm);
  const std::string path = (dir / "checkpoint_a.h5").string();
  write_checkpoint(comm, path, s.p, s.records.records, registry_header(comm), cell_map(s.dec));
  // Read under a map unlike the writer's slabs: cells dealt out to the ranks in turn.
  std::vector<int> owner(static_cast<std::size_t>(s.grid.n_cells()));
  for (std::size_t c = 0; c < owner.size(); ++c) owner[c] = int((c * 7 + 3) % comm.size());
  const Decomposition dealt(s.grid, owner, comm.size());
  CheckpointReader reader(comm, path);
  EXPECT_EQ(reader.header().step, 7);
  EXPECT_EQ(reader.map_problem(), "");
  const CellMap& m = reader.stored_map();
  EXPECT_EQ(m.n_ranks, comm.size());
  EXPECT_EQ(m.dims, s.grid.dims());
  EXPECT_TRUE(
      std::equal(m.owner.begin(), m.owner.end(), s.dec.owners().begin(), s.dec.owners().end()));
  const OwnedCheckpoint got = reader.read_owned(dealt, kAnySpecies, Vec3::Zero(), Vec3::Ones());
  const Particles& p = got.particles;
  ASSERT_EQ(p.n_owned, p.size());
  std::string bad;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bad += compare(p, i, kCheckpointed, 0, false);
    if (std::memcmp(p.x_rebuild[i].data(), p.x[i].data(), 24) != 0)
      bad += "x_rebuild is not the position; ";
    if (dealt.owner(s.grid.index(s.grid.coords(p.x[i]))) != comm.rank())
      bad += "particle " + std::to_string(p.id[i]) + " is not in a cell of this rank; ";
  }
  bad += compare_records(p, got.records);
  EXPECT_EQ(bad, "");
  EXPECT_EQ(comm.sum(std::int64_t(p.size())), kN);
  EXPECT_EQ(comm.sum(std::int64_t(got.records.size())), kN / 3 * 3);
  if (comm.size() > 1) EXPECT_GT(comm.min(std::int64_t(p.size())), 0); // every rank got some
}

TEST(FieldRegistry, ParallelCheckpointReadWithFewerRowsThanRanks) {
  const Comm comm;
  const fs::path dir = test_dir(comm);
  const std::string path = (dir / "checkpoint_a.h5").string();
  const CellGrid grid(Vec3::Zero(), Vec3::Ones(), 0.1);
  const Decomposition dec = Decomposition::horizontal_slabs(grid, comm.size());
  Particles p;
  std::vector<HistoryRecord> records;
  if (comm.is_root()) { // two particles, both written by rank 0
    for (ParticleId id : {ParticleId(2), ParticleId(kN - 1)}) {
      p.resize(p.size() + 1);
      set_distinct(p, p.size() - 1, id, 0);
      for (int h = 0; h < int(id % 3); ++h) records.push_back(history(id, h));
    }
  }
  p.n_owned = p.size();
  write_checkpoint(comm, path, p, records, registry_header(comm, 2));
  CheckpointReader reader(comm, path);
  EXPECT_TRUE(reader.stored_map().empty()); // none written, none read
  EXPECT_EQ(reader.map_problem(), "");
  const OwnedCheckpoint got = reader.read_owned(dec, kAnySpecies, Vec3::Zero(), Vec3::Ones());
  std::string bad;
  for (std::size_t i = 0; i < got.particles.size(); ++i) {
    bad += compare(got.particles, i, kCheckpointed, 0, false);
    if (dec.owner(grid.index(grid.coords(got.particles.x[i]))) != comm.rank())
      bad += "particle " + std::to_string(got.particles.id[i]) + " is not in a cell of this rank; ";
  }
  bad += compare_records(got.particles, got.records);
  EXPECT_EQ(bad, "");
  EXPECT_EQ(comm.sum(std::int64_t(got.particles.size())), 2);
  EXPECT_EQ(comm.sum(std::int64_t(got.records.size())), 2 % 3 + (kN - 1) % 3);
}

// A damaged particle anywhere in the file (here the one with the largest id, in the block of
// whichever rank reads its row) is refused by every rank with the serial check's message.
TEST(FieldRegistry, ParallelCheckpointReadReportsTheFirstBadRowLikeTheSerialCheck) {
  for (const std::string kind : {"duplicate", "species", "nan", "next_id", "outside"}) {
    SCOPED_TRACE(kind);
    MigratedCloud s;
    const Comm& comm = s.comm;
    for (std::size_t i = 0; i < s.p.n_owned; ++i) {
      if (s.p.id[i] != kN - 1) continue;
      if (kind == "duplicate") s.p.id[i] = 5;
      if (kind == "species") s.p.species[i] = -1;
      if (kind == "nan") s.p.x[i].y() = std::numeric_limits<double>::quiet_NaN();
      if (kind == "next_id") s.p.id[i] = kN + 7;
      if (kind == "outside") s.p.x[i].z() = 1.5;
    }
    if (kind == "duplicate") // and a second duplicate, so the count is checked too
      for (std::size_t i = 0; i < s.p.n_owned; ++i)
        if (s.p.id[i] == kN - 2) s.p.id[i] = 0;
    const fs::path dir = test_dir(comm);
    const std::string path = (dir / "checkpoint_a.h5").string();
    write_checkpoint(comm, path, s.p, s.records.records, registry_header(comm));
    std::string serial, parallel;
    try {
      validate_checkpoint(read_checkpoint(path), path, kAnySpecies, Vec3::Zero(), Vec3::Ones());
    } catch (const ParticleStateError& e) {
      serial = e.what();
    }
    try {
      CheckpointReader reader(comm, path);
      reader.read_owned(s.dec, kAnySpecies, Vec3::Zero(), Vec3::Ones());
    } catch (const ParticleStateError& e) {
      parallel = e.what();
    }
    EXPECT_NE(serial, "");
    EXPECT_EQ(parallel, serial);
  }
}

TEST(FieldRegistry, ParallelCheckpointReadRefusesAMissingFileOnEveryRank) {
  const Comm comm;
  const fs::path dir = test_dir(comm);
  const std::string path = (dir / "nothing.h5").string();
  std::string msg;
  try {
    CheckpointReader reader(comm, path);
  } catch (const CheckpointReadError& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg, "'" + path + "': no such file");
}

TEST(FieldRegistry, SnapshotAndMergeKeepEverySnapshottedField) {
  const Comm comm;
  const fs::path dir = test_dir(comm);
  constexpr int kFrames = 2;
  for (int t = 0; t < kFrames; ++t) {
    MigratedCloud s(t);
    SnapshotMeta meta;
    meta.step = 10 * (t + 1);
    meta.time = 1e-3 * (t + 1);
    meta.deck_text = "# registry test";
    meta.deck_sha256 = "0";
    meta.species_names = {"a", "b"};
    meta.box_hi = Vec3::Ones();
    write_snapshot(comm, (dir / "snaps" / snapshot_file_name(t)).string(), s.p, meta,
                   SnapshotOptions{true});
  }
  if (!comm.is_root()) return; // the checks are serial

  // Each snapshot, column by column.
  for (int t = 0; t < kFrames; ++t) {
    const std::string path = (dir / "snaps" / snapshot_file_name(t)).string();
    const std::vector<std::vector<char>> cols = read_snapshot_columns(path, snapshot_columns());
    const auto id_col = reinterpret_cast<const ParticleId*>(cols[0].data());
    ASSERT_EQ(cols[0].size(), std::size_t(kN) * sizeof(ParticleId));
    std::string bad;
    for (std::size_t j = 0; j < std::size_t(kN); ++j) {
      const Particles e = expected(id_col[j], t);
      std::size_t c = 0;
      for_each_field(e, [&](const FieldInfo& f, const auto& column) {
        if (!f.has(kSnapshotted)) return;
        while (snapshot_columns()[c].name != f.snapshot_name) ++c;
        if (std::memcmp(&cols[c][j * f.bytes()], raw(column[0]), f.bytes()) != 0)
          bad += "snapshot " + std::to_string(t) + " id " + std::to_string(id_col[j]) + " " +
                 std::string(f.snapshot_name) + "; ";
      });
    }
    EXPECT_EQ(bad, "");
  }

  // The merged file: per-id tables and time series value[T][N](x3), ids ascending.
  merge::MergeOptions opt;
  opt.run_dir = (dir / "snaps").string();
  opt.output = (dir / "run.h5").string();
  std::ostringstream warn;
  merge::merge_run(opt, warn);
  h5::Object file = h5::open_read(opt.output);
  h5::Object all = h5::open_group(file, "particles/all");
  const std::vector<ParticleId> ids = h5::read_all<std::int64_t>(h5::open_dataset(all, "id"));
  ASSERT_EQ(ids.size(), std::size_t(kN));
  std::string bad;
  for (const FieldInfo& f : kParticleFieldInfo) {
    if (!f.has(kSnapshotted)) continue;
    const std::string name(f.snapshot_name);
    const std::string ds = f.has(kPerParticle) ? name : name + "/value";
    std::vector<char> data;
    if (f.type == ElementType::Float64) {
      const auto v = h5::read_all<double>(h5::open_dataset(all, ds));
      data.assign(reinterpret_cast<const char*>(v.data()),
                  reinterpret_cast<const char*>(v.data() + v.size()));
    } else if (f.type == ElementType::Int32) {
      const auto v = h5::read_all<std::int32_t>(h5::open_dataset(all, ds));
      data.assign(reinterpret_cast<const char*>(v.data()),
                  reinterpret_cast<const char*>(v.data() + v.size()));
    } else {
      const auto v = h5::read_all<std::int64_t>(h5::open_dataset(all, ds));
      data.assign(reinterpret_cast<const char*>(v.data()),
                  reinterpret_cast<const char*>(v.data() + v.size()));
    }
    const int frames = f.has(kPerParticle) ? 1 : kFrames;
    ASSERT_EQ(data.size(), std::size_t(frames) * ids.size() * f.bytes()) << name;
    for (int t = 0; t < frames; ++t)
      for (std::size_t j = 0; j < ids.size(); ++j) {
        const Particles e = expected(ids[j], t);
        for_each_field(e, [&](const FieldInfo& g, const auto& column) {
          if (g.name != f.name) return;
          const std::size_t at = (std::size_t(t) * ids.size() + j) * f.bytes();
          if (std::memcmp(&data[at], raw(column[0]), f.bytes()) != 0)
            bad += name + " frame " + std::to_string(t) + " id " + std::to_string(ids[j]) + "; ";
        });
      }
  }
  EXPECT_EQ(bad, "");
}
