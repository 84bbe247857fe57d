// Cells are the unit of ownership: the domain box is binned into cells no smaller than the
// interaction range, and a cell -> rank map says who owns each cell. A particle belongs to the
// owner of the cell holding its centre. The map is swapped as a whole by a rebalance. No MPI.
#pragma once

#include "segdem/types.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace segdem {

using CellIndex = std::int64_t;

class CellGrid {
public:
  CellGrid() = default;
  // Cells of edge >= min_cell tiling [lo, hi]; the edge is stretched so the box is tiled exactly.
  CellGrid(const Vec3& lo, const Vec3& hi, double min_cell);

  std::array<int, 3> dims() const { return dims_; }
  CellIndex n_cells() const { return static_cast<CellIndex>(dims_[0]) * dims_[1] * dims_[2]; }
  Vec3 lo() const { return lo_; }
  Vec3 cell_edge() const { return edge_; }
  // The integer cell coordinates of a point; may lie outside [0, dims) for points outside.
  std::array<int, 3> coords(const Vec3& x) const;
  bool inside(const std::array<int, 3>& c) const;
  CellIndex index(const std::array<int, 3>& c) const {
    return (static_cast<CellIndex>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  }
  std::array<int, 3> coords_of(CellIndex i) const;
  // Calls f(neighbour index) for the up to 26 cells sharing a face, edge or corner with c.
  template <class F>
  void for_each_neighbor(const std::array<int, 3>& c, F&& f) const;

private:
  Vec3 lo_ = Vec3::Zero();
  Vec3 edge_ = Vec3::Ones();
  Vec3 inv_edge_ = Vec3::Ones();
  std::array<int, 3> dims_{1, 1, 1};
};

template <class F>
void CellGrid::for_each_neighbor(const std::array<int, 3>& c, F&& f) const {
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const std::array<int, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
        if (inside(n)) f(index(n));
      }
}

class Decomposition {
public:
  Decomposition() = default;
  // `version` numbers the maps of a run: whoever caches something derived from a map (the
  // halo's neighbour ranks) compares versions to know it must recompute.
  Decomposition(CellGrid grid, std::vector<int> owner, int n_ranks, std::int64_t version = 0);
  // Equal-width slabs of whole cell layers along the horizontal axis (x or y) with more cells:
  // a hopper fills from the bottom, so vertical cuts share the bed between ranks from the start.
  static Decomposition horizontal_slabs(const CellGrid& grid, int n_ranks);

  const CellGrid& grid() const { return grid_; }
  int n_ranks() const { return n_ranks_; }
  int owner(CellIndex c) const { return owner_[static_cast<std::size_t>(c)]; }
  const std::vector<int>& owners() const { return owner_; }
  std::int64_t version() const { return version_; }
  // Ranks other than `rank` that own a cell touching one of rank's cells, ascending.
  std::vector<int> neighbor_ranks(int rank) const;

private:
  CellGrid grid_;
  std::vector<int> owner_;
  int n_ranks_ = 1;
  std::int64_t version_ = 0;
};

} // namespace segdem
