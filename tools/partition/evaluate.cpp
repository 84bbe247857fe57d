#include "evaluate.hpp"

#include "segdem/parallel/partition.hpp"

#include <algorithm>
#include <numeric>

namespace segdem::partition_tool {

namespace {

// Distinct ranks other than `self` owning a neighbour of cell c.
void neighbour_owners(const CellGrid& grid, const std::vector<int>& owner, CellIndex c, int self,
                      std::vector<int>& out) {
  out.clear();
  grid.for_each_neighbor(grid.coords_of(c), [&](CellIndex n) {
    const int o = owner[static_cast<std::size_t>(n)];
    if (o != self && std::find(out.begin(), out.end(), o) == out.end()) out.push_back(o);
  });
}

} // namespace

MapFigures evaluate_map(const CellGrid& grid, const std::vector<int>& owner, int n_ranks,
                        const CellCounts& counts, const std::vector<double>& work,
                        const CostModel& cost) {
  const auto P = static_cast<std::size_t>(n_ranks);
  MapFigures f;
  f.ranks = n_ranks;
  const std::vector<double> load = part_loads(owner, work, n_ranks);
  const std::vector<double> owned = part_loads(owner, counts.particles, n_ranks);
  f.imbalance = imbalance(load);
  f.particle_imbalance = imbalance(owned);
  f.edge_cut = edge_cut(grid, owner);

  // The halo as Halo::rebuild builds it: a particle goes to every other rank owning a cell next
  // to its own, once per rank. Neighbour ranks: every rank owning an adjacent cell, empty or
  // not (the halo plan messages each of them every step).
  std::vector<double> ghosts(P, 0.0);
  std::vector<char> adjacent(P * P, 0);
  std::vector<int> others;
  for (CellIndex c = 0; c < grid.n_cells(); ++c) {
    const int o = owner[static_cast<std::size_t>(c)];
    neighbour_owners(grid, owner, c, o, others);
    for (int q : others) {
      ghosts[static_cast<std::size_t>(q)] += counts.particles[static_cast<std::size_t>(c)];
      adjacent[static_cast<std::size_t>(o) * P + static_cast<std::size_t>(q)] = 1;
    }
  }
  std::vector<double> split(P, 0.0); // touching pairs with one end on this rank, one elsewhere
  for (const CellPairContacts& p : counts.cross) {
    const int oa = owner[static_cast<std::size_t>(p.a)], ob = owner[static_cast<std::size_t>(p.b)];
    if (oa == ob) continue;
    split[static_cast<std::size_t>(oa)] += static_cast<double>(p.contacts);
    split[static_cast<std::size_t>(ob)] += static_cast<double>(p.contacts);
    f.split_contacts += p.contacts;
  }

  const double total_particles = std::accumulate(owned.begin(), owned.end(), 0.0);
  const double total_work = std::accumulate(load.begin(), load.end(), 0.0);
  double total_ghosts = 0, step_max = 0;
  int neighbour_sum = 0;
  for (std::size_t r = 0; r < P; ++r) {
    const int nbrs = static_cast<int>(
        std::count(adjacent.begin() + static_cast<std::ptrdiff_t>(r * P),
                   adjacent.begin() + static_cast<std::ptrdiff_t>((r + 1) * P), char{1}));
    neighbour_sum += nbrs;
    f.neighbours_max = std::max(f.neighbours_max, nbrs);
    total_ghosts += ghosts[r];
    f.ghosts_max = std::max(f.ghosts_max, static_cast<std::int64_t>(ghosts[r]));
    if (owned[r] > 0)
      f.ghost_ratio_max = std::max(f.ghost_ratio_max, ghosts[r] / owned[r]);
    else
      ++f.empty_ranks;
    const double step = load[r] + cost.ghost_ns * ghosts[r] +
                        0.5 * cost.work.contact_ns * split[r] + cost.message_ns * nbrs;
    step_max = std::max(step_max, step);
    f.neighbours.push_back(nbrs);
    f.step_ns.push_back(step);
  }
  f.work_ns = load;
  f.owned = owned;
  f.ghosts = std::move(ghosts);
  f.split = std::move(split);
  f.neighbours_mean = static_cast<double>(neighbour_sum) / n_ranks;
  f.ghost_ratio = total_particles > 0 ? total_ghosts / total_particles : 0.0;
  f.efficiency = step_max > 0 ? total_work / n_ranks / step_max : 1.0;
  return f;
}

} // namespace segdem::partition_tool
