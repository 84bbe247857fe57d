// Snapshots: one HDF5 file per output time, written collectively by every rank, with H5MD-style
// names (docs/reading-output.md lists the layout). Physics-free: the writer takes the owned range
// [0, n_owned) of a Particles store plus metadata. A serial reader serves tests and tools.
#pragma once

#include "segdem/particle_fields.hpp"
#include "segdem/particles.hpp"
#include "segdem/types.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace segdem {

class Comm;

inline constexpr const char* kSnapshotFormat = "segdem-snapshot";
inline constexpr std::int64_t kSnapshotFormatVersion = 1;

// Identical on every rank (attributes are written collectively).
struct SnapshotMeta {
  std::int64_t step = 0;
  double time = 0;
  int n_ranks = 1;         // ranks of the run; the writer stores comm.size()
  std::string deck_text;   // the resolved deck
  std::string deck_sha256; // sha256_hex(deck_text), compared across snapshots by merge
  std::vector<std::string> species_names;
  Vec3 box_lo = Vec3::Zero();
  Vec3 box_hi = Vec3::Zero();
  std::vector<std::pair<std::string, double>> observables; // names must be unique, without '/'
};

struct SnapshotOptions {
  bool forces = false; // also write /particles/all/force and torque
};

// Collective over comm. Writes path + ".part", closes it, waits for every rank, then rank 0
// renames it to path, so `path` only ever names a complete file. Ranks with no particles take
// part. Particles appear in rank order (rank 0's first); readers sort by id. If the file cannot
// be written on any rank (disk full, an I/O error on one rank), every rank throws the same
// WriteError (io/write_error.hpp) naming the file; the .part file is removed, nothing renamed.
void write_snapshot(const Comm& comm, const std::string& path, const Particles& p,
                    const SnapshotMeta& meta, const SnapshotOptions& opt = {});

// One dataset of /particles/all, in file order: the registry's snapshotted fields
// (particle_fields.hpp, kSnapshotted) with the derived owner_rank after the ones always written,
// then the force-only ones. The writer, the reader's checks, XDMF and segdem-merge use this list.
struct SnapshotColumn {
  std::string name;
  const char* unit = nullptr; // nullptr: dimensionless
  int components = 1;         // [N] or [N, 3]
  ElementType type = ElementType::Float64;
  bool per_particle = false; // constant over a particle's life (merge: a per-id table)
  bool forces_only = false;  // only with SnapshotOptions::forces
};
const std::vector<SnapshotColumn>& snapshot_columns();

// "snap_000042.h5" for index 42 (six digits at least).
std::string snapshot_file_name(std::int64_t index);

// A snapshot read back into plain vectors, in file order.
struct SnapshotData {
  SnapshotMeta meta; // observables in name order
  std::int64_t format_version = 0;
  std::string segdem_version;
  std::string git_sha;
  std::vector<ParticleId> id;
  std::vector<SpeciesIndex> species;
  std::vector<double> radius;
  std::vector<Vec3> position, velocity, omega;
  std::vector<std::int32_t> coordination, owner_rank;
  bool has_forces = false;
  std::vector<Vec3> force, torque; // empty unless has_forces
  std::int64_t n = 0;              // particles in the file (also with SnapshotFields::Header)
  std::size_t size() const { return id.size(); }
};

enum class SnapshotFields {
  All,      // every dataset
  Identity, // metadata plus id, species and radius only (merge's first pass)
  Header,   // metadata only; id holds nothing, but every dataset's shape is still checked
};

// Serial. Validates the whole layout (format attribute, version, every dataset's presence, type
// and shape against N = len(id)) before reading, and throws std::runtime_error naming the file
// and the object: missing file, not HDF5, truncated, not a segdem snapshot, inconsistent lengths.
SnapshotData read_snapshot(const std::string& path, SnapshotFields fields = SnapshotFields::All);

// Serial. The given columns of a snapshot as native bytes (N rows of `components` elements of
// `type`, file order), each checked for shape and type class. For tools that iterate the columns
// (segdem-merge); read_snapshot checks the rest of the layout.
std::vector<std::vector<char>> read_snapshot_columns(const std::string& path,
                                                     const std::vector<SnapshotColumn>& columns);

} // namespace segdem
