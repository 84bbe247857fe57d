#include "contacts.hpp"

#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace segdem::analyze {

namespace {

// Cell key of a position on a grid of edge `h` (positions are finite: frame.cpp checks).
struct CellIndex {
  std::int64_t x, y, z;
  bool operator<(const CellIndex& o) const {
    return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z);
  }
  bool operator==(const CellIndex& o) const = default;
};

} // namespace

ContactGraph find_contacts(const Frame& f, const std::vector<WallSpec>& walls, double gap) {
  const std::size_t n = f.size();
  ContactGraph g;
  g.offset.assign(n + 1, 0);
  g.walls.assign(n, 0);
  if (n == 0) return g;
  const double scale = 1 + gap;
  const double r_max = *std::max_element(f.radius.begin(), f.radius.end());
  const double h = 2 * r_max * scale; // any touching pair lies in neighbouring cells
  std::vector<CellIndex> cell(n);
  for (std::size_t i = 0; i < n; ++i)
    cell[i] = {static_cast<std::int64_t>(std::floor(f.x[i].x() / h)),
               static_cast<std::int64_t>(std::floor(f.x[i].y() / h)),
               static_cast<std::int64_t>(std::floor(f.x[i].z() / h))};
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return cell[a] < cell[b] || (cell[a] == cell[b] && a < b);
  });
  std::vector<CellIndex> sorted_cells(n);
  for (std::size_t k = 0; k < n; ++k) sorted_cells[k] = cell[order[k]];

  std::vector<std::vector<std::int32_t>> partners(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const CellIndex c{cell[i].x + dx, cell[i].y + dy, cell[i].z + dz};
          auto [lo, hi] = std::equal_range(sorted_cells.begin(), sorted_cells.end(), c);
          for (auto it = lo; it != hi; ++it) {
            const std::int32_t j = order[static_cast<std::size_t>(it - sorted_cells.begin())];
            if (static_cast<std::size_t>(j) == i) continue;
            const double reach = scale * (f.radius[i] + f.radius[j]);
            if ((f.x[i] - f.x[j]).squaredNorm() < reach * reach) partners[i].push_back(j);
          }
        }
    std::sort(partners[i].begin(), partners[i].end());
    for (const WallSpec& w : walls)
      if (wall_contact(w.shape, f.x[i], scale * f.radius[i])) ++g.walls[i];
  }
  for (std::size_t i = 0; i < n; ++i)
    g.offset[i + 1] = g.offset[i] + static_cast<std::int64_t>(partners[i].size());
  g.partner.reserve(static_cast<std::size_t>(g.offset[n]));
  for (const auto& p : partners) g.partner.insert(g.partner.end(), p.begin(), p.end());
  return g;
}

} // namespace segdem::analyze
