// Checkpoints: everything that is state, in a layout independent of the rank count (global
// arrays keyed by particle id), written collectively to two alternating files. A restart from
// a checkpoint continues bitwise identically, on any number of ranks.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/insertion.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem {

class Comm;

inline constexpr const char* kCheckpointFormat = "segdem-checkpoint";
inline constexpr std::int64_t kCheckpointFormatVersion = 1;

struct CheckpointHeader {
  std::int64_t step = 0;
  double time = 0;
  double dt = 0;
  ParticleId next_id = 0;
  std::int64_t expected = 0;       // particles that exist globally
  std::int64_t snapshot_count = 0; // snapshots written so far (the next index)
  int n_ranks = 1;
  std::string deck_text;
  std::string deck_sha256;
  FeedState feed;
};

struct CheckpointData {
  CheckpointHeader header;
  Particles particles; // every particle, n_owned = size()
  std::vector<HistoryRecord> records;
};

// The cell -> rank map of the run that wrote a checkpoint: /decomposition/owner, one int32 per
// cell in CellGrid index order, with attributes n_ranks and dims. A resume on the same number of
// ranks and the same grid continues on it (so a rebalanced run resumes on its rebalanced map);
// results do not depend on the map.
struct CellMap {
  std::vector<std::int32_t> owner;
  int n_ranks = 0;
  std::array<int, 3> dims{0, 0, 0};
  bool empty() const { return owner.empty(); }
};
CellMap cell_map(const Decomposition& dec);

// Collective. Writes path + ".part", closes, re-reads its header to verify it, then renames it
// to path. A failure on any rank (disk full, an I/O error) throws WriteError on every rank, naming
// the file; the .part file is removed and the old file at path, like every other, survives.
// An empty map writes no /decomposition.
void write_checkpoint(const Comm& comm, const std::string& path, const Particles& owned,
                      const std::vector<HistoryRecord>& records, const CheckpointHeader& header,
                      const CellMap& map = {});

// Serial. Validates the format and every dataset's shape; throws naming the file and object.
// Every rank that calls it reads every particle: for tools and tests; a resume reads in parallel
// (CheckpointReader).
CheckpointData read_checkpoint(const std::string& path);
CheckpointHeader read_checkpoint_header(const std::string& path);

// A checkpoint that cannot be read in parallel (missing, truncated, inconsistent shapes): thrown
// on every rank alike, naming the file and the object.
class CheckpointReadError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// What one rank gets from a parallel read: its own particles and their history.
struct OwnedCheckpoint {
  Particles particles;                // the particles whose cell this rank owns; n_owned = size()
  std::vector<HistoryRecord> records; // the records whose owner is one of them
};

// A checkpoint opened by every rank of comm for a resume. The constructor reads the header and
// the stored cell -> rank map (small); read_owned then reads each dataset in blocks of about N/P
// rows per rank (collective MPI-IO) and sends every particle, with its history records, to the
// rank that owns its cell, so no rank ever holds more than a share of the file. Every error is
// agreed: all ranks throw the same exception at the same point (ParticleStateError for a
// damaged particle state, CheckpointReadError for a file that cannot be read).
class CheckpointReader {
public:
  CheckpointReader(const Comm& comm, const std::string& path); // collective
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;

  const std::string& path() const;
  const CheckpointHeader& header() const;
  // The stored map, when the file has one that is well formed (else empty).
  const CellMap& stored_map() const;
  // Why a /decomposition/owner present in the file was not taken ("" when absent or fine).
  const std::string& map_problem() const;

  // Collective. Checks every row as validate_checkpoint does, with its messages (the first bad
  // row of the file, ids unique over the whole file, every id below next_id), then sends each
  // particle to dec's owner of its cell. The file is closed afterwards.
  OwnedCheckpoint read_owned(const Decomposition& dec, int n_species, const Vec3& lo,
                             const Vec3& hi);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Checks the particle state of a checkpoint read from `path` before a resume relies on it:
// validate_particle_state (ids unique, species in 0 .. n_species-1, finite values, positive
// radius / mass / inertia, positions inside [lo, hi)) and every id below the header's next_id.
// Throws ParticleStateError naming the file, the dataset and the first bad row.
void validate_checkpoint(const CheckpointData& c, const std::string& path, int n_species,
                         const Vec3& lo, const Vec3& hi);

// The two alternating checkpoint files of a run directory.
std::string checkpoint_path(const std::string& dir, int slot); // slot 0 or 1
// The valid checkpoint with the highest step in dir, or "" if none; `notes` says what was
// skipped and why.
std::string newest_checkpoint(const std::string& dir, std::string& notes);

} // namespace segdem
