// Checkpoints: everything that is state, in a layout independent of the rank count (global
// arrays keyed by particle id), written collectively to two alternating files. A restart from
// a checkpoint continues bitwise identically, on any number of ranks.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/insertion.hpp"
#include "segdem/particles.hpp"

#include <cstdint>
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

// Collective. Writes path + ".part", closes, re-reads its header to verify it, then renames it
// to path. Throws std::runtime_error on every rank on failure (the old file at path survives).
void write_checkpoint(const Comm& comm, const std::string& path, const Particles& owned,
                      const std::vector<HistoryRecord>& records, const CheckpointHeader& header);

// Serial. Validates the format and every dataset's shape; throws naming the file and object.
CheckpointData read_checkpoint(const std::string& path);
CheckpointHeader read_checkpoint_header(const std::string& path);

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
