// Cell -> part maps for rebalancing (design.md 2.2, ecosystem.md Part 4). Pure functions on a
// CellGrid and per-cell weights; no MPI, no Simulation. A part is a rank. Weights are work per
// cell (e.g. a + b*particles + c*contacts, a > 0 so empty cells still count a little).
//
// Conventions: every map is indexed by CellIndex over ALL cells of the grid and names parts in
// [0, n_parts). Structural misuse (a vector of the wrong size, n_parts < 1, a part out of range
// in an input map) throws std::invalid_argument naming the argument. Bad weight *values*
// (negative, NaN) throw too, except in metis_partition, which returns ok = false for them: it
// is the call a running simulation makes on measured data, and it must be able to carry on.
#pragma once

#include "segdem/parallel/decomposition.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace segdem {

// The deck's [balance] method (scene.hpp): one enum, so names cannot drift apart.
using PartitionMethod = BalanceMethod;
const char* partition_method_name(PartitionMethod m); // "static", "sfc", "metis"
std::optional<PartitionMethod> parse_partition_method(std::string_view s); // inverse; else nullopt

// Work per part: loads[p] = sum of weight[c] over cells c with owner[c] == p.
std::vector<double> part_loads(const std::vector<int>& owner, const std::vector<double>& weight,
                               int n_parts);
// max/mean of the loads: the slowest rank sets the step time. 1.0 when the mean is 0 (no work).
double imbalance(const std::vector<double>& loads);

// The cells in the order of a generalized Hilbert curve ("gilbert", J. Cervený) over the grid's
// dims: defined for any dims, cubic or not, power of two or not. Almost every step crosses one
// cell face (all of them on a 2^k cube); when sides are odd a few steps (under 1 % over all boxes
// up to 24^3) are diagonal or skip a cell, never by more than 3 cells. So consecutive runs of
// the curve are compact blobs, which keeps the halo small.
std::vector<CellIndex> sfc_order(const CellGrid& grid);

// Cuts the curve into n_parts consecutive runs: cut k sits at the cell boundary nearest to where
// the weight prefix sum reaches k*W/n_parts. Each load is then within max cell weight of the
// mean (imbalance <= 1 + w_max/mean), except where a run must be widened to hold one cell.
// Deterministic; cuts slide smoothly as weights change, so successive maps differ little.
// Every part gets at least one cell when n_cells >= n_parts; all-zero weights count cells.
std::vector<int> sfc_partition(const CellGrid& grid, const std::vector<double>& weight,
                               int n_parts);

struct MetisResult {
  bool ok = false;
  std::vector<int> owner;          // valid (every cell in [0, n_parts)) whenever ok
  std::int64_t edge_cut = 0;       // METIS objval: cut edges, weighted by the edge weights if given
  int empty_parts = 0;             // parts METIS left without a cell (possible when work is scarce)
  std::int64_t graph_vertices = 0; // vertices of the graph METIS partitioned (after coarsening)
  std::string note; // why not ok, or what is worth knowing (empty parts, trivial case)
};

// Tuning of the METIS call. The defaults are the production choice; they are exposed so a test
// (or a user sweep) can vary them. Invalid values are passed on to METIS, whose error is reported.
struct MetisOptions {
  int seed = 42;       // METIS_OPTION_SEED: a fixed seed makes the map reproducible
  int ncuts = 4;       // METIS_OPTION_NCUTS: best of this many partitionings
  int niter = 10;      // METIS_OPTION_NITER: refinement iterations
  bool contig = true;  // METIS_OPTION_CONTIG: each part one connected blob of graph vertices
                       // (of cells, but for a contracted block whose far cells the bed's
                       // neighbourhood splits: those pieces share one part)
  bool minconn = true; // METIS_OPTION_MINCONN: fewer neighbouring parts, fewer messages
  // With particle counts (halo_weight) given: cells more than one cell away from every particle
  // are contracted into one vertex per block of coarsen_block^3 cells (< 2: none). On a hopper
  // filling from the bottom most of the grid is such empty space, and METIS's time grows with
  // the vertices.
  int coarsen_block = 4;
};

// METIS_PartGraphKway on the graph of ALL cells (empty ones too, so the graph is connected and
// CONTIG is honoured; far from the particles contracted in blocks, see coarsen_block), edges to
// the 26 neighbours (the halo reaches across faces, edges and corners). Vertex weights max(1,
// llround(w*scale)), scale chosen so their sum stays below 2^30 (Debian's METIS has 32-bit idx_t).
// Edge weights: 1, or, if halo_weight (per cell, e.g. particles) is given, 1 + llround((h_i +
// h_j)*scale'): cutting edge i-j sends i's particles one way and j's the other. ubvec is the
// allowed max/mean load (e.g. 1.03). Never throws on a METIS failure: ok = false and note names the
// return code. n_parts == 1 is answered without calling METIS. Cost: with halo_weight (and so the
// contracted empty space) and ncuts 1, 5-13 ms per call on the paper cone's grid at 4 parts and
// up to 3.4 s at 256 parts on a 30k-particle bed (docs/balance.md, docs/scaling.md); with unit
// edge weights and no contraction, seconds on hopper grids (up to 12 s) and a worse map (CONTIG
// over a mostly empty grid). So pass halo_weight, and consider ncuts = 1 when rebalancing often.
MetisResult metis_partition(const CellGrid& grid, const std::vector<double>& weight,
                            const std::vector<double>* halo_weight, int n_parts, double ubvec,
                            int seed);
MetisResult metis_partition(const CellGrid& grid, const std::vector<double>& weight,
                            const std::vector<double>* halo_weight, int n_parts, double ubvec,
                            const MetisOptions& options);

// Renames the parts of new_owner so the new map overlaps old_owner as much as possible, overlap
// measured by moved_weight per cell (particles per cell: what overlaps need not migrate). METIS
// numbers parts arbitrarily; without this almost every particle would move. Exact: the
// n_parts x n_parts assignment is solved by the Hungarian algorithm, O(n_parts^3) worst case,
// warm-started from each part's best match (1024 parts: about 0.1 s here). Deterministic: ties
// go to the lowest part numbers in scan order.
std::vector<int> relabel_for_overlap(const std::vector<int>& old_owner,
                                     const std::vector<int>& new_owner, int n_parts,
                                     const std::vector<double>& moved_weight);

// The weight that stays in place going from old_owner to new_owner as they are: the sum of
// moved_weight over cells where the two maps agree (what relabel_for_overlap maximises).
double overlap_weight(const std::vector<int>& old_owner, const std::vector<int>& new_owner,
                      const std::vector<double>& moved_weight);

// Unordered 26-neighbour cell pairs whose owners differ: the unit-weight METIS edge cut.
std::int64_t edge_cut(const CellGrid& grid, const std::vector<int>& owner);

} // namespace segdem
