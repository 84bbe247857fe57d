// Tagged particles followed from the feed to rest: which ones (an id list, or a reproducible
// random sample per species of the final state), their states at every frame, and per particle
// the time to stop, path length and final place.
#pragma once

#include "analysis.hpp"
#include "frame.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace segdem::analyze {

// The tracked ids, ascending: `ids` that exist in the final frame (an unknown id is an error),
// plus `per_species` ids of each species drawn with `seed` (the same for the same final state).
std::vector<ParticleId> select_tracked(const Frame& final_frame, const std::vector<ParticleId>& ids,
                                       int per_species, std::uint64_t seed);

// Trivially copyable, so ranks can send it as bytes.
struct TrackPoint {
  ParticleId id = 0;
  std::int32_t species = 0;
  std::int32_t frame = 0; // index into the run's frames
  std::int64_t step = 0;
  double time = 0, x = 0, y = 0, z = 0, h = 0, r = 0, xi = 0, speed = 0;
};

std::vector<TrackPoint> track_points(const Frame& f, int frame_index,
                                     const std::vector<ParticleId>& tracked,
                                     const AnalysisContext& ctx);

// `points` of every frame, any order. Rows of trajectories.csv and trajectory_summary.csv.
std::string trajectory_rows(std::vector<TrackPoint> points, const std::vector<std::string>& labels,
                            const std::vector<std::string>& species_names);
std::string trajectory_summary_rows(std::vector<TrackPoint> points,
                                    const std::vector<std::string>& species_names, double v_still);

} // namespace segdem::analyze
