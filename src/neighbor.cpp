#include "segdem/neighbor.hpp"

#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace segdem {

namespace {

// Search bins for the pair list, separate from the ownership cells: bins as small as the
// smallest pair cutoff, one CSR list per species, and a stencil per species pair just wide
// enough for that pair's cutoff. In a 2 mm / 5 mm mixture a small particle then checks ~40
// candidates instead of the ~340 in the 27 ownership cells around it.
struct SpeciesBins {
  Vec3 origin = Vec3::Zero();
  double inv_edge = 1;
  std::array<int, 3> lo{}, dims{1, 1, 1};
  int n_species = 0;
  std::vector<std::array<int, 3>> bin; // bin coords of each particle
  std::vector<std::int32_t> start;     // (species * n_bins + bin) -> first slot in `index`
  std::vector<std::int32_t> index;     // particles grouped by (species, bin), ascending slot
  std::vector<int> reach;              // bins to search, per (species_i, species_j)

  SpeciesBins(const Particles& p, int n_sp, double skin) : n_species(n_sp) {
    std::vector<double> r(static_cast<std::size_t>(n_sp), 0.0);
    for (std::size_t i = 0; i < p.size(); ++i)
      r[p.species[i]] = std::max(r[p.species[i]], p.radius[i]);
    double r_min = std::numeric_limits<double>::infinity();
    for (double v : r)
      if (v > 0) r_min = std::min(r_min, v);
    if (!std::isfinite(r_min)) r_min = 1;
    const double edge = 2 * r_min + skin;
    inv_edge = 1.0 / edge;
    reach.resize(static_cast<std::size_t>(n_sp * n_sp));
    for (int a = 0; a < n_sp; ++a)
      for (int b = 0; b < n_sp; ++b)
        reach[a * n_sp + b] = static_cast<int>(std::ceil((r[a] + r[b] + skin) * inv_edge));
    const std::size_t n = p.size();
    bin.resize(n);
    std::array<int, 3> hi{};
    lo.fill(std::numeric_limits<int>::max());
    hi.fill(std::numeric_limits<int>::min());
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) {
        bin[i][d] = static_cast<int>(std::floor(p.x[i][d] * inv_edge));
        lo[d] = std::min(lo[d], bin[i][d]);
        hi[d] = std::max(hi[d], bin[i][d]);
      }
    }
    if (n == 0) lo = hi = {0, 0, 0};
    for (int d = 0; d < 3; ++d) dims[d] = hi[d] - lo[d] + 1;
    const std::size_t n_bins = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    start.assign(n_bins * n_sp + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[key(p.species[i], bin[i]) + 1];
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    index.resize(n);
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      index[fill[key(p.species[i], bin[i])]++] = static_cast<std::int32_t>(i);
  }
  std::size_t key(int species, const std::array<int, 3>& c) const {
    const std::size_t n_bins = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    return species * n_bins +
           (static_cast<std::size_t>(c[2] - lo[2]) * dims[1] + (c[1] - lo[1])) * dims[0] +
           (c[0] - lo[0]);
  }
};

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
  const SpeciesBins bins(p, n_species, 2 * base);
  std::vector<double> r_sp(static_cast<std::size_t>(n_species), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i)
    r_sp[static_cast<std::size_t>(p.species[i])] =
        std::max(r_sp[static_cast<std::size_t>(p.species[i])], p.radius[i]);
  // Owned particles search, and ghosts whose allowance is above the base (a fast ghost finds
  // its slow owned partners, which search only as far as their own allowance needs).
  const auto searches = [&](std::size_t k) { return k < p.n_owned || allow[k] > base; };
  // Which side of a pair lists it, so that it is listed once: the larger allowance (its search
  // reaches the other), then the owned side, then the lower id.
  const auto takes = [&](std::size_t i, std::size_t j) {
    if (!searches(j)) return true;
    if (allow[i] != allow[j]) return allow[i] > allow[j];
    const bool io = i < p.n_owned, jo = j < p.n_owned;
    if (io != jo) return io;
    return p.id[i] < p.id[j];
  };
  std::vector<std::int32_t> a, b;
  const std::size_t expect = pairs.a.capacity() + 64; // like the last list (clear() keeps it)
  a.reserve(expect);
  b.reserve(expect);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!searches(i)) continue;
    const auto& c = bins.bin[i];
    for (int sj = 0; sj < n_species; ++sj) {
      if (r_sp[static_cast<std::size_t>(sj)] == 0) continue; // no particle of that species
      const int s = static_cast<int>(std::ceil(
          (p.radius[i] + r_sp[static_cast<std::size_t>(sj)] + 2 * allow[i]) * bins.inv_edge));
      std::array<int, 3> from{}, to{};
      for (int d = 0; d < 3; ++d) {
        from[d] = std::max(c[d] - s, bins.lo[d]);
        to[d] = std::min(c[d] + s, bins.lo[d] + bins.dims[d] - 1);
      }
      for (int z = from[2]; z <= to[2]; ++z)
        for (int y = from[1]; y <= to[1]; ++y) {
          // One row of bins along x is contiguous in the CSR.
          const std::size_t k0 = bins.key(sj, {from[0], y, z}), k1 = bins.key(sj, {to[0], y, z});
          for (auto q = bins.start[k0]; q < bins.start[k1 + 1]; ++q) {
            const auto ju = static_cast<std::size_t>(bins.index[q]);
            if (ju == i) continue;
            if (i >= p.n_owned && ju >= p.n_owned) continue; // neither owned here
            if (!takes(i, ju)) continue;
            const double cut = p.radius[i] + p.radius[ju] + allow[i] + allow[ju];
            if ((p.x[i] - p.x[ju]).squaredNorm() >= cut * cut) continue;
            const bool i_first = p.id[i] < p.id[ju];
            a.push_back(i_first ? static_cast<std::int32_t>(i) : bins.index[q]);
            b.push_back(i_first ? bins.index[q] : static_cast<std::int32_t>(i));
          }
        }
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

void append_wall_candidates(const Particles& p, std::size_t i, const std::vector<WallSpec>& walls,
                            double reach, WallList& list) {
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (!wall_contact(walls[w].shape, p.x[i], p.radius[i] + reach)) continue;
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
      pairs.a.push_back(a);
      pairs.b.push_back(b);
      pairs.type.push_back(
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
  gather.entry.resize(static_cast<std::size_t>(gather.offset.back()));
  std::vector<std::int32_t> fill(gather.offset.begin(), gather.offset.end() - 1);
  for_each_end(pairs, n, 0, pairs.size(), [&](std::size_t i, std::int32_t e) {
    gather.entry[static_cast<std::size_t>(fill[i]++)] = e;
  });
  for (std::size_t i = 0; i < n; ++i)
    sort_by_partner(p, pairs, gather.entry.data() + gather.offset[i],
                    gather.entry.data() + gather.offset[i + 1]);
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
