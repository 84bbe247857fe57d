// Figures of one cell -> rank map of a saved state: work balance, the halo each rank would
// receive, its neighbour ranks, and a predicted parallel efficiency. Serial, no MPI.
#pragma once

#include "cell_load.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace segdem::partition_tool {

// Per-step time of rank r, in ns:
//   work_r + ghost_ns * ghosts_r + contact_ns / 2 * split_contacts_r + message_ns * neighbours_r
// work_r sums the cell work of r's cells; a touching pair split between two ranks is evaluated
// on both (no reverse force communication), so each side pays the half the cell work left out.
struct CostModel {
  WorkModel work;
  double ghost_ns = 0;   // per ghost received per step (halo refresh)
  double message_ns = 0; // per neighbour rank per step (one message each way)
};

struct MapFigures {
  std::string method;
  int ranks = 0;
  bool ok = true;     // false: the method failed (note says why); the figures are not set
  std::string note;   // the method's own remark (METIS failure, empty parts)
  double seconds = 0; // time to compute the map
  double imbalance = 1, particle_imbalance = 1; // max / mean over ranks
  int empty_ranks = 0;                          // ranks owning no particle
  double ghost_ratio = 0;     // all ghosts / all particles: mean halo per owned particle
  double ghost_ratio_max = 0; // max over ranks with particles of ghosts_r / owned_r
  std::int64_t ghosts_max = 0;
  double neighbours_mean = 0;
  int neighbours_max = 0;
  std::int64_t edge_cut = 0;       // 26-neighbour cell pairs split between ranks
  std::int64_t split_contacts = 0; // touching pairs split between ranks
  double efficiency = 1;           // (total work / ranks) / max_r step time
  // Per rank, for plots and checks: work (ns), owned particles, ghosts, neighbour ranks, split
  // contacts, predicted step time (ns).
  std::vector<double> work_ns, owned, ghosts, neighbours, split, step_ns;
};

MapFigures evaluate_map(const CellGrid& grid, const std::vector<int>& owner, int n_ranks,
                        const CellCounts& counts, const std::vector<double>& work,
                        const CostModel& cost);

} // namespace segdem::partition_tool
