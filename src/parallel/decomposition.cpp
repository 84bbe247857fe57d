#include "segdem/parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace segdem {

CellGrid::CellGrid(const Vec3& lo, const Vec3& hi, double min_cell) : lo_(lo) {
  for (int d = 0; d < 3; ++d) {
    const double span = hi[d] - lo[d];
    dims_[d] = std::max(1, static_cast<int>(std::floor(span / min_cell)));
    edge_[d] = span / dims_[d];
    inv_edge_[d] = 1.0 / edge_[d];
  }
}

std::array<int, 3> CellGrid::coords(const Vec3& x) const {
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d) {
    c[d] = static_cast<int>(std::floor((x[d] - lo_[d]) * inv_edge_[d]));
    // A point exactly on the upper face of the box belongs to the last cell.
    if (c[d] == dims_[d] && x[d] - lo_[d] <= edge_[d] * dims_[d]) c[d] = dims_[d] - 1;
  }
  return c;
}

bool CellGrid::inside(const std::array<int, 3>& c) const {
  return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < dims_[0] && c[1] < dims_[1] &&
         c[2] < dims_[2];
}

std::array<int, 3> CellGrid::coords_of(CellIndex i) const {
  const int x = static_cast<int>(i % dims_[0]);
  const CellIndex rest = i / dims_[0];
  return {x, static_cast<int>(rest % dims_[1]), static_cast<int>(rest / dims_[1])};
}

Decomposition::Decomposition(CellGrid grid, std::vector<int> owner, int n_ranks,
                             std::int64_t version)
    : grid_(std::move(grid)), owner_(std::move(owner)), n_ranks_(n_ranks), version_(version) {
  if (static_cast<CellIndex>(owner_.size()) != grid_.n_cells())
    throw std::invalid_argument("cell->rank map has the wrong size");
  for (int r : owner_)
    if (r < 0 || r >= n_ranks_) throw std::invalid_argument("cell->rank map names a bad rank");
}

Decomposition Decomposition::horizontal_slabs(const CellGrid& grid, int n_ranks) {
  const auto dims = grid.dims();
  const int axis = dims[1] > dims[0] ? 1 : 0;
  std::vector<int> owner(static_cast<std::size_t>(grid.n_cells()));
  for (CellIndex i = 0; i < grid.n_cells(); ++i) {
    const int layer = grid.coords_of(i)[axis];
    owner[static_cast<std::size_t>(i)] =
        std::min(n_ranks - 1, static_cast<int>(static_cast<long>(layer) * n_ranks / dims[axis]));
  }
  return Decomposition(grid, std::move(owner), n_ranks);
}

std::vector<int> Decomposition::neighbor_ranks(int rank) const {
  std::set<int> ranks;
  for (CellIndex i = 0; i < grid_.n_cells(); ++i) {
    if (owner(i) != rank) continue;
    grid_.for_each_neighbor(grid_.coords_of(i), [&](CellIndex n) {
      if (owner(n) != rank) ranks.insert(owner(n));
    });
  }
  return {ranks.begin(), ranks.end()};
}

} // namespace segdem
