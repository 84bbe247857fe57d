// segdem-merge: all snapshots of a run -> one H5MD-style trajectory file sorted by particle id,
// plus an XDMF index. Streams: one snapshot in memory at a time, plus the table of ids.
// Layout and fill values: docs/reading-output.md.
#pragma once

#include "segdem/io/deck_diff.hpp"
#include "segdem/types.hpp"

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace segdem::merge {

inline constexpr const char* kRunFormat = "segdem-run";
inline constexpr std::int64_t kRunFormatVersion = 1;
inline constexpr double kFillFloat = std::numeric_limits<double>::quiet_NaN();
inline constexpr std::int32_t kFillInt = -1;

// Bad input (missing or damaged snapshots, failed integrity checks, existing output): exit 2.
class MergeError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct MergeOptions {
  std::string run_dir;
  std::string output;     // default: run_dir/run.h5; the XDMF goes beside it (.xdmf)
  bool skip_bad = false;  // warn about a bad snapshot and leave it out instead of failing
  bool overwrite = false; // replace an existing output file
};

// One snapshot that passed the checks, in step order.
struct SnapshotEntry {
  std::string path;
  std::int64_t step = 0;
  double time = 0;
  std::int64_t n = 0;
  std::vector<std::pair<std::string, double>> observables;
};

// Everything the second pass needs: the snapshots to use and the per-id tables.
struct RunIndex {
  std::vector<SnapshotEntry> snapshots;
  std::vector<ParticleId> ids;          // union over all snapshots, ascending
  std::vector<SpeciesIndex> species;    // per id
  std::vector<double> radius;           // per id
  std::vector<std::string> observables; // union of names, ascending
  std::vector<std::string> species_names;
  std::string deck_text, deck_sha256;
  Vec3 box_lo = Vec3::Zero(), box_hi = Vec3::Zero();
  bool forces = false;              // every snapshot has force and torque
  bool some_forces = false;         // at least one has
  std::vector<std::string> skipped; // with skip_bad: "path: reason"
  // Deliberate deck changes of the run (resumes with --allow-deck-change, recorded by segdem in
  // RUN_DIR/deck_changes.toml) that the snapshots cross: "step S: key: old -> new", in order.
  std::vector<std::string> deck_changes;
  std::vector<std::string> deck_sha256s; // every deck hash of the snapshots, in step order
};

struct MergeReport {
  std::string output, xdmf;
  std::size_t snapshots = 0, particles = 0;
  std::vector<std::string> skipped;
  std::vector<std::string> deck_changes;
};

// First pass: finds RUN_DIR/snap_NNNNNN.h5 (warning about .part files), validates each file and
// the run's integrity (unique ids per snapshot, strictly increasing time, one deck hash, the same
// species and radius for an id everywhere), and builds the id union. Warnings go to `warn`.
RunIndex scan_run(const MergeOptions& opt, std::ostream& warn);

// Second pass: writes `out` (via out + ".part", renamed when complete), one snapshot at a time.
void write_run(const RunIndex& index, const std::string& out);

// The whole merge: output checks, both passes, XDMF. Throws MergeError for bad input.
MergeReport merge_run(const MergeOptions& opt, std::ostream& warn);

} // namespace segdem::merge
