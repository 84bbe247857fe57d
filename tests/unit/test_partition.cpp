// Partitioning library (design.md 2.2): loads and imbalance, the Hilbert-curve order and split,
// METIS on a bottom-heavy hopper-like load, the METIS failure path, exact relabelling against a
// brute-force optimum, and the edge cut against its analytic count.
#include "segdem/parallel/partition.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <numeric>
#include <random>
#include <set>

using namespace segdem;

namespace {

CellGrid unit_grid(int nx, int ny, int nz) {
  return CellGrid(Vec3::Zero(), Vec3(nx, ny, nz), 1.0);
}

// A hopper filling from the bottom: particles occupy an upward-opening cone (radius 2 + 0.3 z
// cells around the box axis) up to height `fill` cells, 40 per full cell, partial cells at the
// cone wall; nothing above. Work per cell = a + b*particles with a small base a > 0.
struct ConeLoad {
  std::vector<double> particles, weight;
};
ConeLoad cone_load(const CellGrid& g, double fill) {
  constexpr double kA = 0.1, kB = 1.0, kFull = 40.0;
  const auto d = g.dims();
  ConeLoad out;
  for (CellIndex c = 0; c < g.n_cells(); ++c) {
    const auto k = g.coords_of(c);
    const double x = k[0] + 0.5 - 0.5 * d[0], y = k[1] + 0.5 - 0.5 * d[1], z = k[2] + 0.5;
    const double inside = std::clamp(2.0 + 0.3 * z - std::hypot(x, y) + 0.5, 0.0, 1.0);
    const double p = z < fill ? std::round(kFull * inside) : 0.0;
    out.particles.push_back(p);
    out.weight.push_back(kA + kB * p);
  }
  return out;
}

bool all_in_range(const std::vector<int>& owner, std::size_t n_cells, int n_parts) {
  return owner.size() == n_cells &&
         std::all_of(owner.begin(), owner.end(), [&](int p) { return p >= 0 && p < n_parts; });
}

int parts_used(const std::vector<int>& owner) {
  return static_cast<int>(std::set<int>(owner.begin(), owner.end()).size());
}

} // namespace

// --- loads and imbalance -----------------------------------------------------------------------

TEST(Partition, LoadsAndImbalance) {
  const std::vector<int> owner{0, 1, 1, 2, 0};
  const std::vector<double> w{1, 2, 3, 4, 5};
  EXPECT_EQ(part_loads(owner, w, 3), (std::vector<double>{6, 5, 4}));
  EXPECT_DOUBLE_EQ(imbalance({6, 5, 4}), 6.0 / 5.0);
  EXPECT_DOUBLE_EQ(imbalance({0, 0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(imbalance({}), 1.0);
  EXPECT_DOUBLE_EQ(imbalance({0, 4}), 2.0);
  EXPECT_THROW(part_loads({0, 3}, {1, 1}, 3), std::invalid_argument);
  EXPECT_THROW(part_loads({0, 1}, {1}, 3), std::invalid_argument);
  EXPECT_THROW(part_loads({0}, {1}, 0), std::invalid_argument);
}

TEST(Partition, MethodNames) {
  for (PartitionMethod m : {PartitionMethod::Static, PartitionMethod::Sfc, PartitionMethod::Metis})
    EXPECT_EQ(parse_partition_method(partition_method_name(m)), m);
  EXPECT_FALSE(parse_partition_method("hilbert").has_value());
}

// --- space-filling curve -----------------------------------------------------------------------

TEST(Partition, SfcOrderVisitsEveryCellOnceInShortSteps) {
  for (const auto& d : std::vector<std::array<int, 3>>{{1, 1, 1},
                                                       {5, 1, 1},
                                                       {1, 1, 7},
                                                       {3, 7, 2},
                                                       {2, 9, 4},
                                                       {6, 5, 7},
                                                       {17, 3, 45},
                                                       {20, 20, 30},
                                                       {33, 4, 61}}) {
    const CellGrid g = unit_grid(d[0], d[1], d[2]);
    const std::vector<CellIndex> order = sfc_order(g);
    ASSERT_EQ(static_cast<CellIndex>(order.size()), g.n_cells());
    std::vector<char> seen(order.size(), 0);
    for (CellIndex c : order) {
      ASSERT_TRUE(c >= 0 && c < g.n_cells());
      ASSERT_FALSE(seen[static_cast<std::size_t>(c)]) << "cell visited twice";
      seen[static_cast<std::size_t>(c)] = 1;
    }
    // The generalized curve takes a few longer steps when sides are odd (its known property);
    // they must stay rare and short, or runs of the curve would not be compact.
    std::size_t face_steps = 0;
    for (std::size_t i = 1; i < order.size(); ++i) {
      const auto a = g.coords_of(order[i - 1]), b = g.coords_of(order[i]);
      int manhattan = 0;
      for (int k = 0; k < 3; ++k) {
        ASSERT_LE(std::abs(a[k] - b[k]), 3)
            << "dims " << d[0] << "x" << d[1] << "x" << d[2] << ": step " << i << " jumps";
        manhattan += std::abs(a[k] - b[k]);
      }
      face_steps += manhattan == 1 ? 1 : 0;
    }
    if (order.size() > 1) {
      EXPECT_GE(static_cast<double>(face_steps) / static_cast<double>(order.size() - 1), 0.96)
          << "dims " << d[0] << "x" << d[1] << "x" << d[2];
    }
  }
}

TEST(Partition, SfcOrderOnPowerOfTwoCubeIsAHilbertCurve) {
  // On a 2^k cube the generalized curve is the classical one: every step crosses one face.
  const CellGrid g = unit_grid(8, 8, 8);
  const std::vector<CellIndex> order = sfc_order(g);
  for (std::size_t i = 1; i < order.size(); ++i) {
    const auto a = g.coords_of(order[i - 1]), b = g.coords_of(order[i]);
    EXPECT_EQ(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]), 1);
  }
}

TEST(Partition, SfcSplitOfConeLoadIsWithinOneCellOfTheMean) {
  const CellGrid g = unit_grid(20, 20, 30);
  const ConeLoad load = cone_load(g, 18);
  const double w_max = *std::max_element(load.weight.begin(), load.weight.end());
  const double total = std::accumulate(load.weight.begin(), load.weight.end(), 0.0);
  for (int n = 2; n <= 8; ++n) {
    const std::vector<int> owner = sfc_partition(g, load.weight, n);
    ASSERT_TRUE(all_in_range(owner, load.weight.size(), n));
    const double imb = imbalance(part_loads(owner, load.weight, n));
    // Each cut lies within half a cell of its target, so each load is within w_max of the mean.
    const double bound = 1.0 + w_max / (total / n);
    EXPECT_LE(imb, bound + 1e-12) << n << " parts";
    EXPECT_LT(bound, 1.03) << "the bound should be tight enough to mean something";
    EXPECT_EQ(owner, sfc_partition(g, load.weight, n)) << "deterministic";
  }
}

TEST(Partition, SfcGivesEveryPartACellEvenWhenOneCellHoldsAllWork) {
  const CellGrid g = unit_grid(6, 6, 6);
  std::vector<double> w(static_cast<std::size_t>(g.n_cells()), 0.0);
  w[100] = 1000;
  for (int n : {2, 8, 216}) {
    const std::vector<int> owner = sfc_partition(g, w, n);
    ASSERT_TRUE(all_in_range(owner, w.size(), n));
    EXPECT_EQ(parts_used(owner), n);
  }
  // All-zero weights fall back to counting cells: equal runs.
  const std::vector<double> zero(w.size(), 0.0);
  const std::vector<double> loads =
      part_loads(sfc_partition(g, zero, 4), std::vector<double>(w.size(), 1.0), 4);
  EXPECT_EQ(loads, (std::vector<double>{54, 54, 54, 54}));
  // More parts than cells: every cell still gets a valid part.
  const CellGrid tiny = unit_grid(2, 1, 1);
  const std::vector<int> owner = sfc_partition(tiny, {1, 1}, 5);
  EXPECT_TRUE(all_in_range(owner, 2, 5));
  EXPECT_EQ(parts_used(owner), 2);
  EXPECT_THROW(sfc_partition(tiny, {1, -1}, 2), std::invalid_argument);
  EXPECT_THROW(sfc_partition(tiny, {1}, 2), std::invalid_argument);
}

// --- METIS -------------------------------------------------------------------------------------

TEST(Partition, MetisBalancesConeLoad) {
  const CellGrid g = unit_grid(20, 20, 30);
  const ConeLoad load = cone_load(g, 18);
  for (int n = 2; n <= 8; ++n) {
    const MetisResult r = metis_partition(g, load.weight, nullptr, n, 1.03, 42);
    ASSERT_TRUE(r.ok) << r.note;
    ASSERT_TRUE(all_in_range(r.owner, load.weight.size(), n));
    EXPECT_EQ(r.empty_parts, 0);
    // Judged on the real weights, not on METIS's rounded ones or its own report.
    EXPECT_LE(imbalance(part_loads(r.owner, load.weight, n)), 1.05) << n << " parts";
    EXPECT_EQ(r.edge_cut, edge_cut(g, r.owner)) << "unit edge weights: objval is the cut";
  }
}

TEST(Partition, MetisIsReproducibleAndTakesHaloWeights) {
  const CellGrid g = unit_grid(12, 6, 20);
  const ConeLoad load = cone_load(g, 12);
  const MetisResult a = metis_partition(g, load.weight, nullptr, 5, 1.03, 7);
  const MetisResult b = metis_partition(g, load.weight, nullptr, 5, 1.03, 7);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.owner, b.owner);
  const MetisResult h = metis_partition(g, load.weight, &load.particles, 5, 1.03, 7);
  ASSERT_TRUE(h.ok) << h.note;
  EXPECT_TRUE(all_in_range(h.owner, load.weight.size(), 5));
  EXPECT_LE(imbalance(part_loads(h.owner, load.weight, 5)), 1.05);
  EXPECT_GE(h.edge_cut, edge_cut(g, h.owner)) << "each cut edge weighs at least 1";
}

TEST(Partition, MetisContractsEmptySpaceAndStillBalances) {
  // A hopper early in its fill: the bed in the bottom 8 of 48 cell layers. Cells more than one
  // cell away from every particle become one vertex per 4^3 block; the bed's cells and their
  // neighbours stay single vertices.
  const CellGrid g = unit_grid(16, 16, 48);
  const ConeLoad load = cone_load(g, 8);
  const auto n = static_cast<std::size_t>(g.n_cells());
  std::set<CellIndex> near_bed;
  std::set<std::array<int, 3>> far_blocks;
  for (CellIndex c = 0; c < g.n_cells(); ++c) {
    const auto x = g.coords_of(c);
    bool near = false;
    for (CellIndex d = 0; d < g.n_cells(); ++d) {
      const auto y = g.coords_of(d);
      if (load.particles[static_cast<std::size_t>(d)] > 0 && std::abs(x[0] - y[0]) <= 1 &&
          std::abs(x[1] - y[1]) <= 1 && std::abs(x[2] - y[2]) <= 1)
        near = true;
    }
    if (near)
      near_bed.insert(c);
    else
      far_blocks.insert({x[0] / 4, x[1] / 4, x[2] / 4});
  }
  for (int parts : {2, 4, 8}) {
    const MetisResult r = metis_partition(g, load.weight, &load.particles, parts, 1.03, 42);
    ASSERT_TRUE(r.ok) << r.note;
    ASSERT_TRUE(all_in_range(r.owner, n, parts));
    EXPECT_EQ(r.graph_vertices, static_cast<std::int64_t>(near_bed.size() + far_blocks.size()));
    EXPECT_LT(r.graph_vertices, static_cast<std::int64_t>(n) / 4);
    EXPECT_LE(imbalance(part_loads(r.owner, load.weight, parts)), 1.05) << parts << " parts";
    // The far cells of one block share one part.
    std::map<std::array<int, 3>, std::set<int>> block_parts;
    for (CellIndex c = 0; c < g.n_cells(); ++c) {
      if (near_bed.count(c)) continue;
      const auto x = g.coords_of(c);
      block_parts[{x[0] / 4, x[1] / 4, x[2] / 4}].insert(r.owner[static_cast<std::size_t>(c)]);
    }
    for (const auto& [block, in] : block_parts) EXPECT_EQ(in.size(), 1u);
    MetisOptions whole;
    whole.seed = 42;
    whole.coarsen_block = 0;
    const MetisResult w = metis_partition(g, load.weight, &load.particles, parts, 1.03, whole);
    ASSERT_TRUE(w.ok) << w.note;
    EXPECT_EQ(w.graph_vertices, static_cast<std::int64_t>(n));
    EXPECT_LE(imbalance(part_loads(w.owner, load.weight, parts)), 1.05);
  }
}

TEST(Partition, MetisOnePartIsTrivial) {
  const CellGrid g = unit_grid(3, 3, 3);
  const MetisResult r = metis_partition(g, std::vector<double>(27, 1.0), nullptr, 1, 1.03, 1);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.owner, std::vector<int>(27, 0));
  EXPECT_EQ(r.edge_cut, 0);
}

TEST(Partition, FewerOccupiedCellsThanParts) {
  // All the work in one cell, 8 parts: must return promptly with a valid map; METIS may leave
  // parts empty, and must then say so.
  const CellGrid g = unit_grid(10, 10, 10);
  for (double base : {0.0, 1e-6}) {
    std::vector<double> w(static_cast<std::size_t>(g.n_cells()), base);
    w[555] = 1000;
    const MetisResult r = metis_partition(g, w, nullptr, 8, 1.03, 42);
    ASSERT_TRUE(r.ok) << r.note;
    EXPECT_TRUE(all_in_range(r.owner, w.size(), 8));
    EXPECT_EQ(r.empty_parts, 8 - parts_used(r.owner));
    if (r.empty_parts > 0) {
      EXPECT_NE(r.note.find("without a cell"), std::string::npos) << r.note;
    }
    EXPECT_TRUE(all_in_range(sfc_partition(g, w, 8), w.size(), 8));
  }
  // More parts than cells at all.
  const CellGrid tiny = unit_grid(2, 2, 1);
  const MetisResult r = metis_partition(tiny, {1, 1, 1, 1}, nullptr, 6, 1.03, 42);
  ASSERT_TRUE(r.ok) << r.note;
  EXPECT_TRUE(all_in_range(r.owner, 4, 6));
  EXPECT_GE(r.empty_parts, 2);
}

TEST(Partition, MetisErrorsAreReportedNotThrown) {
  const CellGrid g = unit_grid(4, 4, 4);
  const std::vector<double> w(64, 1.0);
  // METIS itself rejects an imbalance tolerance below 1 ("Incorrect ubfactor") and ncuts < 1.
  const MetisResult r = metis_partition(g, w, nullptr, 4, 0.9, 42);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.note.find("METIS_ERROR_INPUT"), std::string::npos) << r.note;
  MetisOptions bad;
  bad.ncuts = 0;
  const MetisResult s = metis_partition(g, w, nullptr, 4, 1.03, bad);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.note.find("METIS_ERROR_INPUT"), std::string::npos) << s.note;
  // Bad weight values are run-time data: reported, naming the cell.
  std::vector<double> nan = w;
  nan[5] = std::nan("");
  const MetisResult t = metis_partition(g, nan, nullptr, 4, 1.03, 42);
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.note.find("weight[5]"), std::string::npos) << t.note;
  // Structural misuse throws.
  EXPECT_THROW(metis_partition(g, std::vector<double>(63, 1.0), nullptr, 4, 1.03, 42),
               std::invalid_argument);
}

// --- relabelling -------------------------------------------------------------------------------

namespace {

// The best overlap over all relabellings, by brute force.
double brute_force_overlap(const std::vector<int>& old_owner, const std::vector<int>& new_owner,
                           int n, const std::vector<double>& w) {
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  double best = -1;
  do {
    double kept = 0;
    for (std::size_t c = 0; c < w.size(); ++c)
      if (perm[static_cast<std::size_t>(new_owner[c])] == old_owner[c]) kept += w[c];
    best = std::max(best, kept);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// relabelled is new_owner under a bijection of part names.
bool is_renaming(const std::vector<int>& new_owner, const std::vector<int>& relabelled, int n) {
  std::vector<int> map(static_cast<std::size_t>(n), -1);
  for (std::size_t c = 0; c < new_owner.size(); ++c) {
    int& m = map[static_cast<std::size_t>(new_owner[c])];
    if (m == -1) m = relabelled[c];
    if (m != relabelled[c]) return false;
  }
  std::set<int> images;
  for (int m : map)
    if (m != -1 && !images.insert(m).second) return false;
  return true;
}

} // namespace

TEST(Partition, RelabelIsOptimalAgainstBruteForce) {
  std::mt19937 rng(2024);
  for (int n = 2; n <= 6; ++n)
    for (int trial = 0; trial < 20; ++trial) {
      const std::size_t cells = 30 + rng() % 60;
      std::vector<int> old_owner(cells), new_owner(cells);
      std::vector<double> w(cells);
      for (std::size_t c = 0; c < cells; ++c) {
        old_owner[c] = static_cast<int>(rng() % n);
        new_owner[c] = static_cast<int>(rng() % n);
        w[c] = static_cast<double>(rng() % 10); // integers: sums are exact, ties are real
      }
      const std::vector<int> out = relabel_for_overlap(old_owner, new_owner, n, w);
      ASSERT_TRUE(is_renaming(new_owner, out, n));
      EXPECT_EQ(overlap_weight(old_owner, out, w), brute_force_overlap(old_owner, new_owner, n, w))
          << n << " parts, trial " << trial;
      EXPECT_EQ(out, relabel_for_overlap(old_owner, new_owner, n, w)) << "deterministic";
    }
}

TEST(Partition, RelabelBeatsGreedyMatchingOnManyParts) {
  // Too many parts for brute force: the exact answer can be no worse than SWIFT's greedy
  // permute_regions (largest overlaps first), and on real maps it keeps much more in place.
  const CellGrid g = unit_grid(24, 24, 24);
  std::mt19937 rng(5);
  std::vector<double> w_old(static_cast<std::size_t>(g.n_cells())), w_new(w_old.size());
  for (std::size_t c = 0; c < w_old.size(); ++c) {
    w_old[c] = 1 + rng() % 4;
    w_new[c] = 1 + rng() % 4;
  }
  const int n = 96;
  const std::vector<int> old_owner = sfc_partition(g, w_old, n);
  std::vector<int> new_owner = sfc_partition(g, w_new, n);
  for (int& p : new_owner) p = (p * 37 + 11) % n; // scramble the names
  const std::vector<double> moved(w_old.size(), 1.0);
  const std::vector<int> out = relabel_for_overlap(old_owner, new_owner, n, moved);
  ASSERT_TRUE(is_renaming(new_owner, out, n));

  std::vector<std::array<double, 3>> pairs; // (overlap, new, old)
  std::vector<double> ov(static_cast<std::size_t>(n * n), 0.0);
  for (std::size_t c = 0; c < moved.size(); ++c)
    ov[static_cast<std::size_t>(new_owner[c] * n + old_owner[c])] += moved[c];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (ov[static_cast<std::size_t>(i * n + j)] > 0)
        pairs.push_back({ov[static_cast<std::size_t>(i * n + j)], double(i), double(j)});
  std::sort(pairs.begin(), pairs.end(), [](auto& a, auto& b) { return a[0] > b[0]; });
  std::vector<char> new_taken(n, 0), old_taken(n, 0);
  double greedy = 0;
  for (const auto& p : pairs) {
    const auto i = static_cast<std::size_t>(p[1]), j = static_cast<std::size_t>(p[2]);
    if (new_taken[i] || old_taken[j]) continue;
    new_taken[i] = old_taken[j] = 1;
    greedy += p[0];
  }
  EXPECT_GE(overlap_weight(old_owner, out, moved), greedy);
  EXPECT_GT(overlap_weight(old_owner, out, moved), 0.5 * static_cast<double>(moved.size()));
}

TEST(Partition, RelabelRecoversAPermutedMap) {
  const CellGrid g = unit_grid(20, 20, 30);
  const ConeLoad load = cone_load(g, 18);
  for (int n : {3, 8, 64}) {
    const std::vector<int> old_owner = sfc_partition(g, load.weight, n);
    std::vector<int> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(n));
    std::vector<int> permuted(old_owner.size());
    for (std::size_t c = 0; c < old_owner.size(); ++c)
      permuted[c] = perm[static_cast<std::size_t>(old_owner[c])];
    // Cell counts as the moved weight: every part has cells, so the identity is the unique best.
    EXPECT_EQ(relabel_for_overlap(old_owner, permuted, n, std::vector<double>(old_owner.size(), 1)),
              old_owner)
        << n << " parts";
  }
  EXPECT_THROW(relabel_for_overlap({0, 1}, {0, 2}, 2, {1, 1}), std::invalid_argument);
}

// --- edge cut ----------------------------------------------------------------------------------

TEST(Partition, EdgeCutOfTwoSlabsIsAnalytic) {
  // Split at x = 2 of a 4x5x6 grid: each cell of layer x = 1 touches the (dy, dz) in {-1,0,1}^2
  // cells of layer x = 2 that exist, so the cut is (3*ny - 2) * (3*nz - 2).
  const CellGrid g = unit_grid(4, 5, 6);
  std::vector<int> owner(static_cast<std::size_t>(g.n_cells()));
  for (CellIndex c = 0; c < g.n_cells(); ++c)
    owner[static_cast<std::size_t>(c)] = g.coords_of(c)[0] < 2 ? 0 : 1;
  EXPECT_EQ(edge_cut(g, owner), (3 * 5 - 2) * (3 * 6 - 2));
  EXPECT_EQ(edge_cut(g, std::vector<int>(owner.size(), 0)), 0);
  // Every cell its own part: every 26-neighbour pair is cut. Summing prod_k (n_k - |d_k|) over
  // all 27 offsets d gives prod_k (3 n_k - 2); drop d = 0 and count each pair once.
  std::vector<int> all(owner.size());
  std::iota(all.begin(), all.end(), 0);
  const std::int64_t pairs = ((3 * 4 - 2) * (3 * 5 - 2) * (3 * 6 - 2) - 4 * 5 * 6) / 2;
  EXPECT_EQ(edge_cut(g, all), pairs);
}
