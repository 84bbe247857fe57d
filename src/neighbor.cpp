#include "segdem/neighbor.hpp"

#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace segdem {

namespace {

// Search bins for the pair list, separate from the ownership cells: one grid per species with
// an edge of twice that species' contact reach, 2 (2 r + skin), so that a particle checks few
// candidates of each species (in a 2 mm / 5 mm mixture a small particle would check ~340 in the
// 27 ownership cells around it). Twice the reach, not once: the rows a search visits cost more
// than the extra (branch-free) distance tests, and the bin table stays in cache (on the 30k
// stream bench the search took 0.8 s with bins of one reach, 0.5 s with two, 0.5 s with three).
// Each grid covers its species' bounding box, coarsened if that box is huge (an outlier far
// from the rest): memory stays bounded by the particle count.
struct SpeciesGrid {
  double edge = 1, inv_edge = 1;
  std::array<int, 3> lo{}, dims{1, 1, 1};
  std::vector<std::int32_t> start; // bin -> first position in `slot`; n_bins + 1
  std::vector<std::int32_t> slot;  // the species' particles grouped by bin, ascending slot
  // Position, radius and allowance of the particle at each position of `slot`: a row of bins
  // is then one contiguous run to test, read in order.
  std::vector<double> px, py, pz, pr, pa;

  std::array<int, 3> coords(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) c[d] = static_cast<int>(std::floor(x[d] * inv_edge));
    return c;
  }
  std::size_t bin(int x, int y, int z) const {
    return (static_cast<std::size_t>(z - lo[2]) * dims[1] + static_cast<std::size_t>(y - lo[1])) *
               dims[0] +
           static_cast<std::size_t>(x - lo[0]);
  }
  // Distance from coordinate v to bin b's extent along one axis, a little under the exact
  // value so rounding never drops a bin.
  double gap(double v, int b) const {
    const double g = std::max(b * edge - v, v - (b + 1) * edge);
    return std::max(0.0, g - 1e-9 * edge);
  }
};

// The particles of each species binned on its own grid; for each particle its bin coordinates in
// its species' grid and its position in that grid's `slot` list.
struct SearchBins {
  std::vector<SpeciesGrid> grid;
  std::vector<std::array<int, 3>> cell;
  std::vector<std::int32_t> where;

  // Bins the particles at positions x (p.x, or their reference positions p.x_rebuild).
  SearchBins(const Particles& p, const std::vector<Vec3>& x, const std::vector<double>& allow,
             const std::vector<double>& r_sp, double skin) {
    const std::size_t n = p.size(), n_sp = r_sp.size();
    grid.resize(n_sp);
    cell.resize(n);
    where.resize(n);
    std::vector<std::size_t> count(n_sp, 0);
    std::vector<Vec3> box_lo(n_sp, Vec3::Constant(std::numeric_limits<double>::infinity()));
    std::vector<Vec3> box_hi(n_sp, -box_lo[0]);
    for (std::size_t i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(p.species[i]);
      ++count[s];
      box_lo[s] = box_lo[s].cwiseMin(x[i]);
      box_hi[s] = box_hi[s].cwiseMax(x[i]);
    }
    for (std::size_t s = 0; s < n_sp; ++s) {
      SpeciesGrid& g = grid[s];
      if (count[s] == 0) continue;
      // At most 32 bins per particle of the species plus 2^20 (4 MB of `start`): a bed with a
      // stream over it in a tall domain (~3 per particle) keeps its bins; only a far
      // outlier makes the grid coarser (in steps of 1.25, so a bed's bins grow by 2x in volume).
      const double max_bins = 32.0 * static_cast<double>(count[s]) + (1 << 20);
      g.edge = 2 * (2 * r_sp[s] + skin);
      if (!box_lo[s].allFinite() || !box_hi[s].allFinite())
        throw std::logic_error("build_pair_list: a particle position is not finite");
      const double extent =
          std::max(box_lo[s].cwiseAbs().maxCoeff(), box_hi[s].cwiseAbs().maxCoeff());
      for (;;) {
        g.inv_edge = 1.0 / g.edge;
        if (extent * g.inv_edge > 1e9) { // bin coordinates must fit an int
          g.edge *= 1.25;
          continue;
        }
        double n_bins = 1;
        for (int d = 0; d < 3; ++d) {
          g.lo[d] = static_cast<int>(std::floor(box_lo[s][d] * g.inv_edge));
          g.dims[d] = static_cast<int>(std::floor(box_hi[s][d] * g.inv_edge)) - g.lo[d] + 1;
          n_bins *= g.dims[d];
        }
        if (n_bins <= max_bins) break;
        g.edge *= 1.25;
      }
      g.start.assign(static_cast<std::size_t>(g.dims[0]) * g.dims[1] * g.dims[2] + 1, 0);
    }
    std::vector<std::size_t> bin_of(n);
    for (std::size_t i = 0; i < n; ++i) {
      SpeciesGrid& g = grid[static_cast<std::size_t>(p.species[i])];
      cell[i] = g.coords(x[i]);
      bin_of[i] = g.bin(cell[i][0], cell[i][1], cell[i][2]);
      ++g.start[bin_of[i] + 1];
    }
    for (SpeciesGrid& g : grid) {
      for (std::size_t k = 1; k < g.start.size(); ++k) g.start[k] += g.start[k - 1];
      const std::size_t m = g.start.empty() ? 0 : static_cast<std::size_t>(g.start.back());
      for (auto* v : {&g.px, &g.py, &g.pz, &g.pr, &g.pa}) v->resize(m);
      g.slot.resize(m);
    }
    std::vector<std::vector<std::int32_t>> fill(n_sp);
    for (std::size_t s = 0; s < n_sp; ++s)
      if (!grid[s].start.empty()) fill[s].assign(grid[s].start.begin(), grid[s].start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(p.species[i]);
      where[i] = fill[s][bin_of[i]]++;
      SpeciesGrid& g = grid[s];
      const auto q = static_cast<std::size_t>(where[i]);
      g.slot[q] = static_cast<std::int32_t>(i);
      g.px[q] = x[i][0];
      g.py[q] = x[i][1];
      g.pz[q] = x[i][2];
      g.pr[q] = p.radius[i];
      g.pa[q] = allow[i];
    }
  }
};

// Whether particles at distance (dx, dy, dz) are closer than `cut` (the pair list's test; a pair
// within rounding of its cut may go either way, which the unit test's brute force allows).
inline bool within(double dx, double dy, double dz, double cut) {
  return dx * dx + dy * dy + dz * dz < cut * cut;
}

// Calls visit(q) for the positions q in g.slot of the particles closer to the particle at x
// (radius r, allowance a) than r + r_q + a + a_q, among the bins that come within `reach` of
// x: the rows of bins along x clipped to that sphere. With `half`, only the bins from the
// centre bin `c` on in (z, y, x) order, and in that bin only positions after `after`.
template <class Visit>
void for_each_near(const SpeciesGrid& g, const Vec3& x, double r, double a, double reach, bool half,
                   const std::array<int, 3>& c, std::int32_t after, Visit visit) {
  if (g.slot.empty()) return;
  const double r2 = reach * reach;
  std::array<int, 3> from{}, to{};
  for (int d = 0; d < 3; ++d) {
    from[d] = std::max(static_cast<int>(std::floor((x[d] - reach) * g.inv_edge - 1e-9)), g.lo[d]);
    to[d] = std::min(static_cast<int>(std::floor((x[d] + reach) * g.inv_edge + 1e-9)),
                     g.lo[d] + g.dims[d] - 1);
  }
  if (half) from[2] = std::max(from[2], c[2]);
  constexpr std::int32_t kChunk = 64;
  std::array<std::int32_t, kChunk> hit; // written before read
  for (int z = from[2]; z <= to[2]; ++z) {
    const double gz = g.gap(x[2], z), rz = r2 - gz * gz;
    if (rz < 0) continue;
    const int y0 = half && z == c[2] ? std::max(from[1], c[1]) : from[1];
    for (int y = y0; y <= to[1]; ++y) {
      const double gy = g.gap(x[1], y), ry = rz - gy * gy;
      if (ry < 0) continue;
      const double w = std::sqrt(ry);
      int x0 = std::max(static_cast<int>(std::floor((x[0] - w) * g.inv_edge - 1e-9)), from[0]);
      const int x1 = std::min(static_cast<int>(std::floor((x[0] + w) * g.inv_edge + 1e-9)), to[0]);
      const bool centre_row = half && z == c[2] && y == c[1];
      if (centre_row) x0 = std::max(x0, c[0]);
      if (x0 > x1) continue;
      std::int32_t q = g.start[g.bin(x0, y, z)];
      const std::int32_t q_end = g.start[g.bin(x1, y, z) + 1];
      if (centre_row && x0 == c[0]) q = after + 1;
      // The distance test without a branch, in chunks: the hits are few and unpredictable.
      while (q < q_end) {
        const std::int32_t q1 = std::min(q_end, q + kChunk);
        std::int32_t n_hit = 0;
        for (; q < q1; ++q) {
          const auto u = static_cast<std::size_t>(q);
          const double cut = r + g.pr[u] + a + g.pa[u];
          hit[static_cast<std::size_t>(n_hit)] = q;
          n_hit += within(g.px[u] - x[0], g.py[u] - x[1], g.pz[u] - x[2], cut);
        }
        for (std::int32_t h = 0; h < n_hit; ++h) visit(hit[static_cast<std::size_t>(h)]);
      }
    }
  }
}

// Interleaves the bits of three cell coordinates (21 bits each): the Z-order index.
std::uint64_t morton_index(const std::array<int, 3>& c) {
  const auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  return spread(static_cast<std::uint64_t>(c[0])) | spread(static_cast<std::uint64_t>(c[1])) << 1 |
         spread(static_cast<std::uint64_t>(c[2])) << 2;
}

} // namespace

bool sort_owned_by_cell(Particles& p, const CellGrid& grid, ParticleRecords& records,
                        double max_disorder) {
  std::vector<std::uint64_t> key(p.n_owned);
  std::size_t descents = 0;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    key[i] = morton_index(grid.coords(p.x[i]));
    if (i > 0 && key[i] < key[i - 1]) ++descents;
  }
  if (static_cast<double>(descents) <= max_disorder * static_cast<double>(p.n_owned)) return false;
  std::vector<std::size_t> order(p.n_owned);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) {
    return key[l] != key[r] ? key[l] < key[r] : p.id[l] < p.id[r];
  });
  p.permute(order);
  ParticleRecords sorted;
  sorted.offset.reserve(order.size() + 1);
  sorted.records.reserve(records.records.size());
  for (std::size_t i : order) {
    sorted.records.insert(sorted.records.end(), records.records.begin() + records.offset[i],
                          records.records.begin() + records.offset[i + 1]);
    sorted.offset.push_back(static_cast<std::int32_t>(sorted.records.size()));
  }
  records = std::move(sorted);
  return true;
}

double AllowanceRule::operator()(double speed, double radius) const {
  const double cap = std::max(half_skin, 0.5 * (cell_edge - radius - r_max));
  return std::min(std::max(speed * dt * steps_ahead, half_skin), cap);
}

double AllowanceRule::max_cap(double r_min) const {
  return std::max(half_skin, 0.5 * (cell_edge - r_min - r_max));
}

void build_pair_list(const Particles& p, const std::vector<double>& allow, double base,
                     int n_species, PairList& pairs) {
  const auto n_sp = static_cast<std::size_t>(n_species);
  std::vector<double> r_sp(n_sp, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (allow[i] < base) throw std::logic_error("build_pair_list: an allowance below the base");
    r_sp[p.species[i]] = std::max(r_sp[p.species[i]], p.radius[i]);
  }
  const SearchBins bins(p, p.x, allow, r_sp, 2 * base);
  // Which side lists a pair, so that each is listed once and most are searched from one side
  // only: the larger allowance (its search reaches the other); at equal allowances the species
  // of larger radius (it searches the finer grid of the smaller, with fewer bins per row); in one
  // species the lower (bin z, y, x, position) - a half stencil for the still particles.
  const auto outranks = [&](std::size_t si, std::size_t sj) {
    return r_sp[si] != r_sp[sj] ? r_sp[si] > r_sp[sj] : si > sj;
  };
  const auto before = [&](std::size_t i, std::size_t j) {
    const auto &ci = bins.cell[i], &cj = bins.cell[j];
    if (ci[2] != cj[2]) return ci[2] < cj[2];
    if (ci[1] != cj[1]) return ci[1] < cj[1];
    if (ci[0] != cj[0]) return ci[0] < cj[0];
    return bins.where[i] < bins.where[j];
  };
  std::vector<std::int32_t> a, b;
  const std::size_t expect = pairs.a.capacity() + 64; // like the last list (clear() keeps it)
  a.reserve(expect);
  b.reserve(expect);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool ghost = i >= p.n_owned, fast = allow[i] > base;
    const auto si = static_cast<std::size_t>(p.species[i]);
    for (std::size_t sj = 0; sj < n_sp; ++sj) {
      const SpeciesGrid& g = bins.grid[sj];
      const bool same = sj == si;
      // A still particle leaves the species that outrank its own to them.
      if (!fast && !same && outranks(sj, si)) continue;
      const bool half = !fast && same;
      const double reach = p.radius[i] + r_sp[sj] + 2 * allow[i];
      const auto visit = [&](std::int32_t q) {
        const std::int32_t jq = g.slot[static_cast<std::size_t>(q)];
        const auto j = static_cast<std::size_t>(jq);
        if (ghost && j >= p.n_owned) return; // neither owned here
        if (allow[j] != allow[i]) {
          if (allow[j] > allow[i]) return; // j lists it
        } else if (!same) {
          if (!outranks(si, sj)) return;
        } else if (j == i || (fast && !before(i, j))) {
          return;
        }
        const bool i_first = p.id[i] < p.id[j];
        a.push_back(i_first ? static_cast<std::int32_t>(i) : jq);
        b.push_back(i_first ? jq : static_cast<std::int32_t>(i));
      };
      for_each_near(g, p.x[i], p.radius[i], allow[i], reach, half, bins.cell[i], bins.where[i],
                    visit);
    }
  }
  // Ascending lower slot (a counting sort; within a slot, the order of the search).
  std::vector<std::int32_t> start(p.size() + 1, 0);
  for (std::size_t k = 0; k < a.size(); ++k)
    ++start[static_cast<std::size_t>(std::min(a[k], b[k])) + 1];
  for (std::size_t i = 0; i < p.size(); ++i) start[i + 1] += start[i];
  pairs.a.resize(a.size());
  pairs.b.resize(b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto q =
        static_cast<std::size_t>(start[static_cast<std::size_t>(std::min(a[k], b[k]))]++);
    pairs.a[q] = a[k];
    pairs.b[q] = b[k];
  }
  pairs.by_lower_slot = pairs.size();
  pairs.type.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k)
    pairs.type[k] =
        static_cast<std::uint8_t>(p.species[pairs.a[k]] * n_species + p.species[pairs.b[k]]);
}

std::size_t add_pairs_of_movers(const Particles& p, const std::vector<double>& allow,
                                const std::vector<std::int32_t>& movers,
                                const std::vector<std::uint8_t>& is_mover, int n_species,
                                PairList& pairs) {
  if (movers.empty()) return 0;
  const auto n_sp = static_cast<std::size_t>(n_species);
  std::vector<double> r_sp(n_sp, 0.0), a_sp(n_sp, 0.0); // per species: largest radius, allowance
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto s = static_cast<std::size_t>(p.species[i]);
    r_sp[s] = std::max(r_sp[s], p.radius[i]);
    a_sp[s] = std::max(a_sp[s], allow[i]);
  }
  // Every particle at its reference position: a pair of a mover and a particle that has not
  // moved its allowance since its own reference is then tested exactly as a rebuild tests it.
  // (The bins as a rebuild sizes them, for the smallest allowance: only their size depends on it.)
  const double base = *std::min_element(allow.begin(), allow.begin() + static_cast<long>(p.size()));
  const SearchBins bins(p, p.x_rebuild, allow, r_sp, 2 * base);
  const std::size_t before = pairs.size();
  for (std::int32_t mq : movers) {
    const auto m = static_cast<std::size_t>(mq);
    const bool ghost = m >= p.n_owned;
    for (std::size_t sj = 0; sj < n_sp; ++sj) {
      const SpeciesGrid& g = bins.grid[sj];
      const double reach = p.radius[m] + r_sp[sj] + allow[m] + a_sp[sj];
      const auto visit = [&](std::int32_t q) {
        const std::int32_t jq = g.slot[static_cast<std::size_t>(q)];
        const auto j = static_cast<std::size_t>(jq);
        if (j == m || (ghost && j >= p.n_owned)) return; // itself, or neither owned here
        if (is_mover[j] && p.id[j] < p.id[m]) return;    // two movers: the lower id lists it
        const bool m_first = p.id[m] < p.id[j];
        const std::int32_t a = m_first ? mq : jq, b = m_first ? jq : mq;
        pairs.push(a, b,
                   static_cast<std::uint8_t>(p.species[static_cast<std::size_t>(a)] * n_species +
                                             p.species[static_cast<std::size_t>(b)]));
      };
      for_each_near(g, p.x_rebuild[m], p.radius[m], allow[m], reach, false, bins.cell[m],
                    bins.where[m], visit);
    }
  }
  return pairs.size() - before;
}

void append_wall_candidates(const Particles& p, std::size_t i, const std::vector<WallSpec>& walls,
                            double reach, WallList& list) {
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (!wall_contact(walls[w].shape, p.x[i], p.radius[i] + reach)) continue;
    for (auto* v : {&list.particle, &list.wall, &list.element, &list.slot})
      reserve_gently(*v, v->size() + 1);
    list.particle.push_back(static_cast<std::int32_t>(i));
    list.wall.push_back(static_cast<std::int32_t>(w));
    list.element.push_back(0); // analytic walls are one element
    list.slot.push_back(-1);
  }
}

std::size_t add_pairs_of_new(const Particles& p, const std::vector<std::int32_t>& fresh,
                             double skin, double r_max, int n_species, PairList& pairs) {
  // `skin` here is the new particle's gap bound: its allowance plus the most any other
  // particle may still move (twice the largest allowance).
  if (fresh.empty()) return 0;
  // Only particles near the new ones can be partners: one pass with a box test, then all
  // pairs among the few that remain.
  Vec3 lo = p.x[static_cast<std::size_t>(fresh[0])], hi = lo;
  for (std::int32_t s : fresh) {
    lo = lo.cwiseMin(p.x[static_cast<std::size_t>(s)]);
    hi = hi.cwiseMax(p.x[static_cast<std::size_t>(s)]);
  }
  const double reach = 2 * r_max + skin;
  lo.array() -= reach;
  hi.array() += reach;
  std::vector<std::int32_t> near;
  for (std::size_t j = 0; j < p.size(); ++j)
    if ((p.x[j].array() >= lo.array()).all() && (p.x[j].array() <= hi.array()).all())
      near.push_back(static_cast<std::int32_t>(j));
  std::vector<std::int32_t> sorted_fresh(fresh);
  std::sort(sorted_fresh.begin(), sorted_fresh.end());
  const auto is_new = [&](std::int32_t j) {
    return std::binary_search(sorted_fresh.begin(), sorted_fresh.end(), j);
  };
  const std::size_t before = pairs.size();
  for (std::int32_t s : fresh) {
    const auto i = static_cast<std::size_t>(s);
    for (std::int32_t jq : near) {
      const auto j = static_cast<std::size_t>(jq);
      if (j == i) continue;
      if (is_new(jq) && p.id[j] > p.id[i]) continue;  // a new-new pair is found from its higher id
      if (i >= p.n_owned && j >= p.n_owned) continue; // neither owned here
      const double cut = p.radius[i] + p.radius[j] + skin;
      if ((p.x[i] - p.x[j]).squaredNorm() >= cut * cut) continue;
      const bool i_first = p.id[i] < p.id[j];
      const auto a = static_cast<std::int32_t>(i_first ? i : j);
      const auto b = static_cast<std::int32_t>(i_first ? j : i);
      pairs.push(a, b,
                 static_cast<std::uint8_t>(p.species[static_cast<std::size_t>(a)] * n_species +
                                           p.species[static_cast<std::size_t>(b)]));
    }
  }
  return pairs.size() - before;
}

void build_wall_list(const Particles& p, const std::vector<WallSpec>& walls,
                     const std::vector<double>& allow, WallList& list) {
  list.particle.clear();
  list.wall.clear();
  list.element.clear();
  list.slot.clear();
  list.offset.assign(p.n_owned + 1, 0);
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    append_wall_candidates(p, i, walls, 2 * allow[i], list);
    list.offset[i + 1] = static_cast<std::int32_t>(list.particle.size());
  }
  list.touching.clear();
  list.slot.assign(list.size(), -1);
  list.force.clear();
  list.torque.clear();
}

namespace {

ParticleId partner_id(const Particles& p, const PairList& pairs, std::int32_t e) {
  const auto k = static_cast<std::size_t>(GatherList::candidate_of(e));
  return p.id[static_cast<std::size_t>(GatherList::is_a(e) ? pairs.b[k] : pairs.a[k])];
}

// Ascending partner id within [lo, hi): the summation order of design.md 2.3. A particle has a
// handful of candidates, so insertion sort.
void sort_by_partner(const Particles& p, const PairList& pairs, std::int32_t* lo,
                     std::int32_t* hi) {
  for (std::int32_t* s = lo + 1; s < hi; ++s) {
    const std::int32_t e = *s;
    const ParticleId key = partner_id(p, pairs, e);
    std::int32_t* q = s;
    for (; q > lo && partner_id(p, pairs, q[-1]) > key; --q) *q = q[-1];
    *q = e;
  }
}

// Counts each owned particle's entries among candidates [from, to) into count[i + 1] and, with
// `fill`, writes them at fill[i]++.
template <class Visit>
void for_each_end(const PairList& pairs, std::size_t n_owned, std::size_t from, std::size_t to,
                  Visit visit) {
  for (std::size_t k = from; k < to; ++k) {
    const auto ia = static_cast<std::size_t>(pairs.a[k]), ib = static_cast<std::size_t>(pairs.b[k]);
    const auto e = static_cast<std::int32_t>(2 * k);
    if (ia < n_owned) visit(ia, e + 1);
    if (ib < n_owned) visit(ib, e);
  }
}

} // namespace

void build_gather_list(const Particles& p, const PairList& pairs, GatherList& gather) {
  const std::size_t n = p.n_owned;
  gather.offset.assign(n + 1, 0);
  for_each_end(pairs, n, 0, pairs.size(),
               [&](std::size_t i, std::int32_t) { ++gather.offset[i + 1]; });
  for (std::size_t i = 0; i < n; ++i) gather.offset[i + 1] += gather.offset[i];
  // Each entry with its partner's id beside it, so the sort compares without looking it up.
  struct Keyed {
    ParticleId partner;
    std::int32_t entry;
  };
  std::vector<Keyed> keyed(static_cast<std::size_t>(gather.offset.back()));
  std::vector<std::int32_t> fill(gather.offset.begin(), gather.offset.end() - 1);
  for_each_end(pairs, n, 0, pairs.size(), [&](std::size_t i, std::int32_t e) {
    keyed[static_cast<std::size_t>(fill[i]++)] = {partner_id(p, pairs, e), e};
  });
  gather.entry.resize(keyed.size());
  for (std::size_t i = 0; i < n; ++i) {
    Keyed* lo = keyed.data() + gather.offset[i];
    Keyed* hi = keyed.data() + gather.offset[i + 1];
    std::int32_t* out = gather.entry.data() + gather.offset[i];
    const auto m = hi - lo;
    if (m > 32) { // a fast particle's long list
      std::sort(lo, hi, [](const Keyed& l, const Keyed& r) { return l.partner < r.partner; });
      for (std::ptrdiff_t q = 0; q < m; ++q) out[q] = lo[q].entry;
      continue;
    }
    // A handful each: every entry goes to its rank among the (distinct) partner ids, counted
    // without a branch (an insertion sort mispredicted on every other comparison).
    std::uint64_t placed = 0;
    for (std::ptrdiff_t q = 0; q < m; ++q) {
      std::ptrdiff_t rank = 0;
      for (std::ptrdiff_t r = 0; r < m; ++r) rank += lo[r].partner < lo[q].partner;
      out[rank] = lo[q].entry;
      placed |= std::uint64_t{1} << rank;
    }
    // A partner listed twice would leave a place unwritten (and a force silently wrong).
    if (placed != (std::uint64_t{1} << m) - 1)
      throw std::logic_error("build_gather_list: a particle has the same partner twice");
  }
}

void extend_gather_list(const Particles& p, const PairList& pairs, std::size_t first_new,
                        GatherList& gather) {
  const std::size_t n = p.n_owned, n_old = gather.offset.size() - 1;
  std::vector<std::int32_t> added(n + 1, 0);
  for_each_end(pairs, n, first_new, pairs.size(),
               [&](std::size_t i, std::int32_t) { ++added[i + 1]; });
  std::vector<std::int32_t> offset(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t old = i < n_old ? gather.offset[i + 1] - gather.offset[i] : 0;
    offset[i + 1] = offset[i] + old + added[i + 1];
  }
  std::vector<std::int32_t> entry(static_cast<std::size_t>(offset.back()));
  std::vector<std::int32_t> fill(n);
  for (std::size_t i = 0; i < n; ++i) { // the old entries first, then the new ones
    const std::int32_t* from = gather.entry.data() + (i < n_old ? gather.offset[i] : 0);
    const std::int32_t old = i < n_old ? gather.offset[i + 1] - gather.offset[i] : 0;
    std::copy_n(from, old, entry.data() + offset[i]);
    fill[i] = offset[i] + old;
  }
  for_each_end(pairs, n, first_new, pairs.size(), [&](std::size_t i, std::int32_t e) {
    entry[static_cast<std::size_t>(fill[i]++)] = e;
  });
  for (std::size_t i = 0; i < n; ++i) // sorted old entries: the insertion sort merges
    if (added[i + 1] > 0)
      sort_by_partner(p, pairs, entry.data() + offset[i], entry.data() + offset[i + 1]);
  gather.offset = std::move(offset);
  gather.entry = std::move(entry);
}

} // namespace segdem
