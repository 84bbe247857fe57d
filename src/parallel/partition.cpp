// Loads, imbalance, edge cut and the space-filling-curve split. METIS and the relabelling live
// in partition_metis.cpp and partition_relabel.cpp.
#include "segdem/parallel/partition.hpp"

#include "partition_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace segdem {

const char* partition_method_name(PartitionMethod m) {
  switch (m) {
  case PartitionMethod::Static:
    return "static";
  case PartitionMethod::Sfc:
    return "sfc";
  case PartitionMethod::Metis:
    return "metis";
  }
  return "?";
}

std::optional<PartitionMethod> parse_partition_method(std::string_view s) {
  for (PartitionMethod m : {PartitionMethod::Static, PartitionMethod::Sfc, PartitionMethod::Metis})
    if (s == partition_method_name(m)) return m;
  return std::nullopt;
}

std::vector<double> part_loads(const std::vector<int>& owner, const std::vector<double>& weight,
                               int n_parts) {
  detail::check_parts(n_parts, "part_loads");
  detail::check_same_size(owner.size(), weight.size(), "part_loads: owner", "weight");
  detail::check_map(owner, n_parts, "part_loads: owner");
  std::vector<double> loads(static_cast<std::size_t>(n_parts), 0.0);
  for (std::size_t c = 0; c < owner.size(); ++c)
    loads[static_cast<std::size_t>(owner[c])] += weight[c];
  return loads;
}

double imbalance(const std::vector<double>& loads) {
  if (loads.empty()) return 1.0;
  double sum = 0, max = loads.front();
  for (double l : loads) {
    sum += l;
    max = std::max(max, l);
  }
  const double mean = sum / static_cast<double>(loads.size());
  return mean > 0 ? max / mean : 1.0;
}

std::int64_t edge_cut(const CellGrid& grid, const std::vector<int>& owner) {
  detail::check_same_size(owner.size(), static_cast<std::size_t>(grid.n_cells()), "edge_cut: owner",
                          "grid cells");
  std::int64_t cut = 0;
  for (CellIndex c = 0; c < grid.n_cells(); ++c) {
    const int oc = owner[static_cast<std::size_t>(c)];
    grid.for_each_neighbor(grid.coords_of(c), [&](CellIndex n) {
      if (n > c && owner[static_cast<std::size_t>(n)] != oc) ++cut; // each pair once
    });
  }
  return cut;
}

// --- generalized Hilbert curve -----------------------------------------------------------------
// The recursive construction of J. Cervený's "gilbert" (generalized Hilbert curve for arbitrary
// cuboids): the box is spanned from corner p by a major axis a and two minor axes b, c (each a
// vector along one grid axis, its length the box extent, its sign the direction of travel). The
// box is halved along the long axes (halves rounded to even lengths where possible, so the
// sub-curves join with unit steps) and the pieces are visited in Hilbert order.
namespace {

struct I3 {
  int x = 0, y = 0, z = 0;
};
I3 operator+(I3 a, I3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
I3 operator-(I3 a, I3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
I3 operator-(I3 a) {
  return {-a.x, -a.y, -a.z};
}
int sgn(int v) {
  return (v > 0) - (v < 0);
}
I3 sgn(I3 a) {
  return {sgn(a.x), sgn(a.y), sgn(a.z)};
}
int floor_half(int v) {
  return v >= 0 ? v / 2 : -((-v + 1) / 2);
} // floor(v / 2)
I3 floor_half(I3 a) {
  return {floor_half(a.x), floor_half(a.y), floor_half(a.z)};
}
int length(I3 a) {
  return std::abs(a.x + a.y + a.z);
} // one component is non-zero

class Gilbert {
public:
  explicit Gilbert(const CellGrid& grid) : grid_(grid) {}
  std::vector<CellIndex> take() { return std::move(order_); }

  void walk(I3 p, I3 a, I3 b, I3 c) {
    const int w = length(a), h = length(b), d = length(c);
    const I3 da = sgn(a), db = sgn(b), dc = sgn(c);
    if (h == 1 && d == 1) return line(p, da, w);
    if (w == 1 && d == 1) return line(p, db, h);
    if (w == 1 && h == 1) return line(p, dc, d);

    I3 a2 = floor_half(a), b2 = floor_half(b), c2 = floor_half(c);
    if (length(a2) % 2 && w > 2) a2 = a2 + da; // prefer even halves
    if (length(b2) % 2 && h > 2) b2 = b2 + db;
    if (length(c2) % 2 && d > 2) c2 = c2 + dc;

    if (2 * w > 3 * h && 2 * w > 3 * d) { // long along a: split a only
      walk(p, a2, b, c);
      walk(p + a2, a - a2, b, c);
    } else if (3 * h > 4 * d) { // flat in c: split a and b
      walk(p, b2, c, a2);
      walk(p + b2, a, b - b2, c);
      walk(p + (a - da) + (b2 - db), -b2, c, -(a - a2));
    } else if (3 * d > 4 * h) { // flat in b: split a and c
      walk(p, c2, a2, b);
      walk(p + c2, a, b, c - c2);
      walk(p + (a - da) + (c2 - dc), -c2, -(a - a2), b);
    } else { // split all three
      walk(p, b2, c2, a2);
      walk(p + b2, c, a2, b - b2);
      walk(p + (b2 - db) + (c - dc), a, -b2, -(c - c2));
      walk(p + (a - da) + b2 + (c - dc), -c, -(a - a2), b - b2);
      walk(p + (a - da) + (b2 - db), -b2, c2, -(a - a2));
    }
  }

private:
  void line(I3 p, I3 step, int n) {
    for (int i = 0; i < n; ++i, p = p + step) order_.push_back(grid_.index({p.x, p.y, p.z}));
  }

  const CellGrid& grid_;
  std::vector<CellIndex> order_;
};

} // namespace

std::vector<CellIndex> sfc_order(const CellGrid& grid) {
  const auto [nx, ny, nz] = grid.dims();
  Gilbert g(grid);
  // The longest side is the major axis, as in the reference construction.
  if (nx >= ny && nx >= nz)
    g.walk({}, {nx, 0, 0}, {0, ny, 0}, {0, 0, nz});
  else if (ny >= nx && ny >= nz)
    g.walk({}, {0, ny, 0}, {nx, 0, 0}, {0, 0, nz});
  else
    g.walk({}, {0, 0, nz}, {nx, 0, 0}, {0, ny, 0});
  return g.take();
}

// --- SFC split ---------------------------------------------------------------------------------

std::vector<int> sfc_partition(const CellGrid& grid, const std::vector<double>& weight,
                               int n_parts) {
  detail::check_parts(n_parts, "sfc_partition");
  const auto n_cells = static_cast<std::size_t>(grid.n_cells());
  detail::check_same_size(weight.size(), n_cells, "sfc_partition: weight", "grid cells");
  detail::check_weights(weight, "sfc_partition: weight");
  const std::vector<CellIndex> order = sfc_order(grid);

  // prefix[i] = weight of the first i cells along the curve; no work at all counts cells.
  double total = 0;
  for (double w : weight) total += w;
  std::vector<double> prefix(n_cells + 1, 0.0);
  for (std::size_t i = 0; i < n_cells; ++i)
    prefix[i + 1] = prefix[i] + (total > 0 ? weight[static_cast<std::size_t>(order[i])] : 1.0);
  total = prefix[n_cells];

  // cut[k] = curve position where part k starts; cut[n_parts] = n_cells.
  const auto np = static_cast<std::size_t>(n_parts);
  std::vector<std::size_t> cut(np + 1, 0);
  cut[np] = n_cells;
  for (std::size_t k = 1; k < np; ++k) {
    const double target = total * static_cast<double>(k) / static_cast<double>(np);
    const auto it = std::lower_bound(prefix.begin(), prefix.end(), target); // prefix[i] >= target
    std::size_t i = static_cast<std::size_t>(it - prefix.begin());
    if (i > 0 && target - prefix[i - 1] <= prefix[i] - target) --i; // the nearer cell boundary
    cut[k] = i;
  }
  if (n_cells >= np) { // at least one cell per part: widen runs forwards, then backwards
    for (std::size_t k = 1; k < np; ++k) cut[k] = std::max(cut[k], cut[k - 1] + 1);
    for (std::size_t k = np - 1; k >= 1; --k) cut[k] = std::min(cut[k], cut[k + 1] - 1);
  } else {
    for (std::size_t k = 1; k < np; ++k) cut[k] = std::min(k, n_cells);
  }

  std::vector<int> owner(n_cells, 0);
  for (std::size_t k = 0; k < np; ++k)
    for (std::size_t i = cut[k]; i < cut[k + 1]; ++i)
      owner[static_cast<std::size_t>(order[i])] = static_cast<int>(k);
  return owner;
}

} // namespace segdem
