#include "cell_load.hpp"

#include <algorithm>

namespace segdem::partition_tool {

namespace {

CellIndex cell_of(const CellGrid& grid, const Vec3& x) {
  std::array<int, 3> c = grid.coords(x);
  const auto d = grid.dims();
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k], 0, d[k] - 1); // validated states are inside
  return grid.index(c);
}

} // namespace

CellCounts count_cells(const CellGrid& grid, const std::vector<Vec3>& x,
                       const std::vector<double>& radius) {
  const auto n_cells = static_cast<std::size_t>(grid.n_cells());
  CellCounts out;
  out.particles.assign(n_cells, 0.0);
  out.contacts.assign(n_cells, 0.0);

  // Cell list by counting sort: particles of cell c are order[start[c] .. start[c + 1]).
  std::vector<CellIndex> cell(x.size());
  std::vector<std::size_t> start(n_cells + 1, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    cell[i] = cell_of(grid, x[i]);
    ++start[static_cast<std::size_t>(cell[i]) + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  std::vector<std::size_t> order(x.size()), fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < x.size(); ++i) order[fill[static_cast<std::size_t>(cell[i])]++] = i;

  auto touch = [&](std::size_t i, std::size_t j) {
    const double reach = radius[i] + radius[j];
    return (x[i] - x[j]).squaredNorm() < reach * reach;
  };
  for (CellIndex c = 0; c < grid.n_cells(); ++c) {
    const auto uc = static_cast<std::size_t>(c);
    out.particles[uc] = static_cast<double>(start[uc + 1] - start[uc]);
    if (start[uc + 1] == start[uc]) continue;
    for (std::size_t p = start[uc]; p < start[uc + 1]; ++p) // pairs inside the cell
      for (std::size_t q = p + 1; q < start[uc + 1]; ++q)
        if (touch(order[p], order[q])) {
          out.contacts[uc] += 1.0;
          ++out.total_contacts;
        }
    grid.for_each_neighbor(grid.coords_of(c), [&](CellIndex nb) { // each cell pair once
      if (nb < c) return;
      const auto un = static_cast<std::size_t>(nb);
      std::int64_t k = 0;
      for (std::size_t p = start[uc]; p < start[uc + 1]; ++p)
        for (std::size_t q = start[un]; q < start[un + 1]; ++q) k += touch(order[p], order[q]);
      if (k == 0) return;
      out.contacts[uc] += 0.5 * static_cast<double>(k);
      out.contacts[un] += 0.5 * static_cast<double>(k);
      out.total_contacts += k;
      out.cross.push_back({c, nb, k}); // each (c, nb > c) is visited once
    });
  }
  return out;
}

std::vector<double> cell_work(const CellCounts& counts, const WorkModel& m) {
  std::vector<double> w(counts.particles.size());
  for (std::size_t c = 0; c < w.size(); ++c)
    w[c] = m.cell_ns + m.particle_ns * counts.particles[c] + m.contact_ns * counts.contacts[c];
  return w;
}

} // namespace segdem::partition_tool
