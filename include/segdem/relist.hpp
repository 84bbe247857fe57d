// Re-listing the movers: when a few particles have moved their allowance (the falling stream
// over a still bed), only their candidates are replaced; the rest of the lists and the
// particle order stay as they are. A mover that came next to another rank sends it a copy,
// one that left a rank's neighbourhood drops its copy there, and one that came into another
// rank's cell is handed to that rank (handover.hpp; Simulation::relist_movers). The lists stay
// a superset of the touching contacts, so results are bitwise those of a full rebuild (each
// force sums its touching contacts in partner-id order). No MPI here.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <vector>

namespace segdem {

// The new index of every candidate when those with a mover (is_mover by slot) are removed, -1
// for a removed one; drop_pairs() then removes them, keeping the order of the others (so the
// first pairs.by_lower_slot stay in ascending lower slot).
std::vector<std::int32_t> kept_pairs(const std::vector<std::uint8_t>& is_mover,
                                     const PairList& pairs);
void drop_pairs(const std::vector<std::int32_t>& new_of_old, PairList& pairs);
// Renumbers the gather entries by new_of_old and leaves out the removed candidates; every
// particle keeps its partner order.
void remap_gather_list(const std::vector<std::int32_t>& new_of_old, GatherList& gather);
// The owned movers' wall candidates found again within twice their (new) allowance, the other
// particles' kept; old_of_new gets each new candidate's index in the old list (the same
// particle, wall and element), or -1.
void relist_walls(const Particles& p, const std::vector<WallSpec>& walls,
                  const std::vector<double>& allow, const std::vector<std::uint8_t>& is_mover,
                  WallList& list, std::vector<std::int32_t>& old_of_new);

} // namespace segdem
