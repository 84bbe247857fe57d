// One particle state to analyse (a snapshot, the final state or one frame of a merged run), as
// plain vectors sorted by particle id, so every table is independent of the rank count of the run.
#pragma once

#include "segdem/types.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem::analyze {

// Bad or incomplete input: what() names the file and the problem (exit code 2).
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  std::string source; // file it came from ("run.h5 frame 7" for a merged run)
  std::string label;  // short name for tables: "snap_000012", "final"
  std::int64_t step = 0;
  double time = 0;
  std::vector<std::string> species_names;
  std::string deck_text; // the resolved deck stored with the state
  std::vector<ParticleId> id;
  std::vector<SpeciesIndex> species;
  std::vector<double> radius;
  std::vector<Vec3> x, v;
  std::vector<std::int32_t> coordination; // as written by the run (particles + walls)
  std::size_t size() const { return id.size(); }
};

// A snapshot or final state (format "segdem-snapshot"), rows sorted by id.
Frame read_state_frame(const std::string& path, const std::string& label);

// Where the frames of a run are. Either snapshots of a run folder (validated by segdem-merge's
// scan: one deck, increasing time, consistent ids) or the frames of a merged run.h5.
struct FrameSource {
  std::string path;                  // as given
  bool merged = false;               // a run.h5 of segdem-merge
  std::vector<std::string> files;    // snapshots in step order (not merged)
  std::vector<std::string> labels;   // one per frame
  std::int64_t merged_frames = 0;    // merged: number of frames
  std::string final_state;           // RUN_DIR/final.h5 if present, else empty
  std::vector<std::string> warnings; // e.g. .part files left by a killed run
  std::size_t frames() const { return labels.size(); }
};

// `path` is a run folder (snapshots, optional final.h5) or a merged run file (*.h5).
FrameSource find_frames(const std::string& path);

// Frame k of the source (0 <= k < frames()).
Frame read_frame(const FrameSource& src, std::size_t k);

} // namespace segdem::analyze
