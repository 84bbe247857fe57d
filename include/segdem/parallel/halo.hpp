// Ghost halo: copies of particles owned elsewhere that lie in cells touching this rank's cells.
// The exchange plan is built at each neighbour rebuild and reused by the per-step refresh, which
// ships only the fields the active contact law reads. Messages go only to neighbouring ranks.
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"

#include <cstdint>
#include <vector>

namespace segdem {

class Halo {
public:
  Halo() = default;
  Halo(const Decomposition& decomposition, int rank, GhostFields fields);

  // Drops the old ghosts and receives the new ones (full particle data), building the plan.
  void rebuild(const Comm& comm, const Decomposition& decomposition, Particles& p);
  // Refreshes the ghosts' moving fields through the current plan.
  void refresh(const Comm& comm, Particles& p);

  std::size_t ghosts_received() const;
  std::size_t copies_sent() const;
  const std::vector<int>& neighbor_ranks() const { return ranks_; }

private:
  std::vector<int> ranks_;                      // neighbouring ranks, ascending
  std::vector<std::vector<std::int32_t>> send_; // per neighbour: owned slots to copy
  std::vector<std::size_t> recv_count_;         // per neighbour: ghosts received
  GhostFields fields_;
  std::vector<std::vector<double>> out_, in_; // refresh buffers, kept to avoid per-step allocation
};

} // namespace segdem
