// Contacts of a frame found from positions and radii alone: particle pairs that overlap (centre
// distance < (1 + gap)(r_i + r_j)) and particle-wall overlaps with the deck's walls. With gap 0
// this is the engine's own touching rule, so the counts reproduce the file's coordination.
#pragma once

#include "frame.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <vector>

namespace segdem::analyze {

struct ContactGraph {
  std::vector<std::int64_t> offset;  // CSR: partners of i are partner[offset[i] .. offset[i+1])
  std::vector<std::int32_t> partner; // row indices, ascending; every pair appears from both sides
  std::vector<std::int32_t> walls;   // wall contacts per particle
  int particle_cn(std::size_t i) const { return static_cast<int>(offset[i + 1] - offset[i]); }
  std::int64_t pairs() const { return static_cast<std::int64_t>(partner.size() / 2); }
};

ContactGraph find_contacts(const Frame& f, const std::vector<WallSpec>& walls, double gap);

} // namespace segdem::analyze
