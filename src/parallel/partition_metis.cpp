// METIS k-way partition of the cell graph (ecosystem.md 4.1, 4.3).
#include "partition_check.hpp"
#include "segdem/parallel/partition.hpp"

#include <algorithm>
#include <cmath>
#include <metis.h>
#include <sstream>

namespace segdem {

// Debian builds METIS with 32-bit idx_t and real_t; other builds may use 64 bits. The budget
// below keeps every sum METIS forms inside 32 bits either way.
static_assert(sizeof(idx_t) == 4 || sizeof(idx_t) == 8, "unexpected METIS idx_t");

namespace {

// Upper bound on the sum of all vertex weights and on the sum of all edge weights: 2^30 leaves a
// factor two below INT32_MAX for METIS's own products with the imbalance factor (SWIFT MR #1009
// overflowed without such a margin).
constexpr double kWeightBudget = 1073741824.0; // 2^30

const char* status_name(int rc) {
  switch (rc) {
  case METIS_OK:
    return "METIS_OK";
  case METIS_ERROR_INPUT:
    return "METIS_ERROR_INPUT";
  case METIS_ERROR_MEMORY:
    return "METIS_ERROR_MEMORY";
  case METIS_ERROR:
    return "METIS_ERROR";
  }
  return "an unknown METIS return code";
}

struct CsrGraph {
  std::vector<idx_t> xadj, adjncy, vwgt, adjwgt;
};

// The graph's vertices: one per cell that holds particles or touches one that does, and one per
// block of block^3 cells for the rest (empty space far from the bed: it costs almost nothing,
// and METIS's time grows with the vertices, so it is contracted). vertex_of[c] is cell c's
// vertex; vertices are numbered in order of their first cell. block < 2 or no particle counts:
// one vertex per cell.
struct Coarsening {
  std::vector<idx_t> vertex_of;
  idx_t n_vertices = 0;
};

Coarsening coarsen_empty(const CellGrid& grid, const std::vector<double>* particles, int block) {
  const auto n = static_cast<std::size_t>(grid.n_cells());
  Coarsening k;
  k.vertex_of.resize(n);
  if (!particles || block < 2) {
    for (std::size_t c = 0; c < n; ++c) k.vertex_of[c] = static_cast<idx_t>(c);
    k.n_vertices = static_cast<idx_t>(n);
    return k;
  }
  std::vector<char> near_bed(n, 0);
  for (std::size_t c = 0; c < n; ++c) {
    if ((*particles)[c] <= 0) continue;
    near_bed[c] = 1;
    grid.for_each_neighbor(grid.coords_of(static_cast<CellIndex>(c)),
                           [&](CellIndex nb) { near_bed[static_cast<std::size_t>(nb)] = 1; });
  }
  const auto dims = grid.dims();
  const auto blocks_along = [&](int d) { return (dims[d] + block - 1) / block; };
  std::vector<idx_t> block_vertex(
      static_cast<std::size_t>(blocks_along(0)) * blocks_along(1) * blocks_along(2), -1);
  for (std::size_t c = 0; c < n; ++c) {
    if (near_bed[c]) {
      k.vertex_of[c] = k.n_vertices++;
      continue;
    }
    const auto x = grid.coords_of(static_cast<CellIndex>(c));
    const std::size_t b = (static_cast<std::size_t>(x[2] / block) * blocks_along(1) +
                           static_cast<std::size_t>(x[1] / block)) *
                              blocks_along(0) +
                          static_cast<std::size_t>(x[0] / block);
    if (block_vertex[b] < 0) block_vertex[b] = k.n_vertices++;
    k.vertex_of[c] = block_vertex[b];
  }
  return k;
}

// Per-vertex sums of a per-cell quantity.
std::vector<double> sum_per_vertex(const Coarsening& k, const std::vector<double>& per_cell) {
  std::vector<double> out(static_cast<std::size_t>(k.n_vertices), 0.0);
  for (std::size_t c = 0; c < per_cell.size(); ++c)
    out[static_cast<std::size_t>(k.vertex_of[c])] += per_cell[c];
  return out;
}

// 26-neighbour edges between the vertices' cells; each undirected edge appears from both ends
// (sorted, once however many cell pairs it stands for), no self loops.
void build_adjacency(const CellGrid& grid, const Coarsening& k, CsrGraph& g) {
  std::vector<std::vector<idx_t>> nbrs(static_cast<std::size_t>(k.n_vertices));
  for (CellIndex c = 0; c < grid.n_cells(); ++c) {
    const idx_t u = k.vertex_of[static_cast<std::size_t>(c)];
    grid.for_each_neighbor(grid.coords_of(c), [&](CellIndex nb) {
      const idx_t v = k.vertex_of[static_cast<std::size_t>(nb)];
      if (v != u) nbrs[static_cast<std::size_t>(u)].push_back(v);
    });
  }
  g.xadj.assign(nbrs.size() + 1, 0);
  g.adjncy.clear();
  for (std::size_t u = 0; u < nbrs.size(); ++u) {
    auto& list = nbrs[u];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    g.adjncy.insert(g.adjncy.end(), list.begin(), list.end());
    g.xadj[u + 1] = static_cast<idx_t>(g.adjncy.size());
  }
}

// vwgt = max(1, llround(w * scale)): sum <= scale*W + 1.5*n <= budget.
void vertex_weights(const std::vector<double>& w, CsrGraph& g) {
  double total = 0;
  for (double x : w) total += x;
  const double n = static_cast<double>(w.size());
  const double scale = total > 0 ? (kWeightBudget - 1.5 * n) / total : 0.0;
  g.vwgt.resize(w.size());
  for (std::size_t c = 0; c < w.size(); ++c)
    g.vwgt[c] = static_cast<idx_t>(std::max<long long>(1, std::llround(w[c] * scale)));
}

// adjwgt(i, j) = 1 + llround((h_i + h_j) * scale): sum over both directions <= budget.
void edge_weights(const std::vector<double>& h, CsrGraph& g) {
  double total = 0; // sum over directed edges of h_i + h_j
  for (std::size_t c = 0; c + 1 < g.xadj.size(); ++c)
    for (idx_t e = g.xadj[c]; e < g.xadj[c + 1]; ++e)
      total += h[c] + h[static_cast<std::size_t>(g.adjncy[static_cast<std::size_t>(e)])];
  const double n_dir = static_cast<double>(g.adjncy.size());
  const double scale = total > 0 ? (kWeightBudget - 1.5 * n_dir) / total : 0.0;
  g.adjwgt.clear();
  g.adjwgt.reserve(g.adjncy.size());
  for (std::size_t c = 0; c + 1 < g.xadj.size(); ++c)
    for (idx_t e = g.xadj[c]; e < g.xadj[c + 1]; ++e) {
      const double pair = h[c] + h[static_cast<std::size_t>(g.adjncy[static_cast<std::size_t>(e)])];
      g.adjwgt.push_back(static_cast<idx_t>(1 + std::llround(pair * scale)));
    }
}

MetisResult fail(std::string note) {
  MetisResult r;
  r.note = std::move(note);
  return r;
}

std::string describe_bad_weight(const char* what, const std::vector<double>& w, std::size_t c) {
  std::ostringstream s;
  s << what << "[" << c << "] = " << w[c] << ": expected a finite value >= 0";
  return s.str();
}

} // namespace

MetisResult metis_partition(const CellGrid& grid, const std::vector<double>& weight,
                            const std::vector<double>* halo_weight, int n_parts, double ubvec,
                            int seed) {
  MetisOptions options;
  options.seed = seed;
  return metis_partition(grid, weight, halo_weight, n_parts, ubvec, options);
}

MetisResult metis_partition(const CellGrid& grid, const std::vector<double>& weight,
                            const std::vector<double>* halo_weight, int n_parts, double ubvec,
                            const MetisOptions& opt) {
  detail::check_parts(n_parts, "metis_partition");
  const auto n_cells = static_cast<std::size_t>(grid.n_cells());
  detail::check_same_size(weight.size(), n_cells, "metis_partition: weight", "grid cells");
  if (halo_weight)
    detail::check_same_size(halo_weight->size(), n_cells, "metis_partition: halo_weight",
                            "grid cells");
  if (std::size_t c = detail::first_bad_weight(weight); c < n_cells)
    return fail(describe_bad_weight("weight", weight, c));
  if (halo_weight)
    if (std::size_t c = detail::first_bad_weight(*halo_weight); c < n_cells)
      return fail(describe_bad_weight("halo_weight", *halo_weight, c));

  if (n_parts == 1) { // METIS quirk: nparts = 1 is not a partitioning problem for it
    MetisResult r;
    r.ok = true;
    r.owner.assign(n_cells, 0);
    r.note = "n_parts = 1: every cell in part 0, METIS not called";
    return r;
  }
  if (static_cast<double>(n_cells) * 26 >= kWeightBudget)
    return fail("grid of " + std::to_string(n_cells) +
                " cells is too large for a 32-bit METIS graph (26 edges per cell)");

  // Contracted empty space keeps the graph connected (contracting vertex sets of a connected
  // graph leaves it connected), so CONTIG still holds for the vertices.
  const Coarsening k = coarsen_empty(grid, halo_weight, opt.coarsen_block);
  CsrGraph g;
  build_adjacency(grid, k, g);
  vertex_weights(sum_per_vertex(k, weight), g);
  if (halo_weight) edge_weights(sum_per_vertex(k, *halo_weight), g);

  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NUMBERING] = 0;
  options[METIS_OPTION_OBJTYPE] = METIS_OBJTYPE_CUT;
  options[METIS_OPTION_SEED] = opt.seed;
  options[METIS_OPTION_NCUTS] = opt.ncuts;
  options[METIS_OPTION_NITER] = opt.niter;
  options[METIS_OPTION_CONTIG] = opt.contig ? 1 : 0;
  options[METIS_OPTION_MINCONN] = opt.minconn ? 1 : 0;

  idx_t nvtxs = k.n_vertices, ncon = 1, nparts = n_parts, objval = 0;
  real_t ub = static_cast<real_t>(ubvec);
  std::vector<idx_t> part(static_cast<std::size_t>(nvtxs), -1);
  const int rc = METIS_PartGraphKway(&nvtxs, &ncon, g.xadj.data(), g.adjncy.data(), g.vwgt.data(),
                                     nullptr, halo_weight ? g.adjwgt.data() : nullptr, &nparts,
                                     nullptr, &ub, options, &objval, part.data());
  if (rc != METIS_OK) {
    std::ostringstream s;
    s << "METIS_PartGraphKway returned " << status_name(rc) << " (" << rc << ") for " << n_cells
      << " cells into " << n_parts << " parts, ubvec " << ubvec << ", ncuts " << opt.ncuts
      << ", niter " << opt.niter;
    return fail(s.str());
  }

  MetisResult r;
  r.owner.resize(n_cells);
  std::vector<char> used(static_cast<std::size_t>(n_parts), 0);
  for (std::size_t c = 0; c < n_cells; ++c) {
    const idx_t q = part[static_cast<std::size_t>(k.vertex_of[c])];
    if (q < 0 || q >= n_parts)
      return fail("METIS put cell " + std::to_string(c) + " in part " + std::to_string(q) +
                  ", outside [0, " + std::to_string(n_parts) + ")");
    r.owner[c] = static_cast<int>(q);
    used[static_cast<std::size_t>(q)] = 1;
  }
  r.graph_vertices = static_cast<std::int64_t>(nvtxs);
  for (char u : used) r.empty_parts += u ? 0 : 1;
  if (r.empty_parts > 0)
    r.note = "METIS left " + std::to_string(r.empty_parts) + " of " + std::to_string(n_parts) +
             " parts without a cell";
  r.edge_cut = static_cast<std::int64_t>(objval);
  r.ok = true;
  return r;
}

} // namespace segdem
