#include "segdem/neighbor.hpp"

#include "segdem/walls.hpp"

#include <algorithm>
#include <numeric>

namespace segdem {

namespace {

// A dense block of cells covering every particle this rank holds, each with its particle list.
struct LocalBins {
  std::array<int, 3> lo{}, dims{};
  std::vector<std::int32_t> head, next; // linked lists per cell
  std::vector<std::array<int, 3>> cell; // cell coords of each particle

  LocalBins(const Particles& p, const CellGrid& grid) {
    const std::size_t n = p.size();
    cell.resize(n);
    std::array<int, 3> hi{};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::numeric_limits<int>::max();
      hi[d] = std::numeric_limits<int>::min();
    }
    for (std::size_t i = 0; i < n; ++i) {
      cell[i] = grid.coords(p.x[i]);
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], cell[i][d]);
        hi[d] = std::max(hi[d], cell[i][d]);
      }
    }
    if (n == 0) lo = hi = {0, 0, 0};
    for (int d = 0; d < 3; ++d) dims[d] = hi[d] - lo[d] + 1;
    head.assign(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], -1);
    next.assign(n, -1);
    // Insert in reverse so each list runs in ascending slot order.
    for (std::size_t k = n; k-- > 0;) {
      const auto slot = local(cell[k]);
      next[k] = head[slot];
      head[slot] = static_cast<std::int32_t>(k);
    }
  }
  std::size_t local(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[2] - lo[2]) * dims[1] + (c[1] - lo[1])) * dims[0] +
           (c[0] - lo[0]);
  }
  bool contains(const std::array<int, 3>& c) const {
    for (int d = 0; d < 3; ++d)
      if (c[d] < lo[d] || c[d] >= lo[d] + dims[d]) return false;
    return true;
  }
};

bool record_less(const HistoryRecord& l, const HistoryRecord& r) {
  return l.owner != r.owner ? l.owner < r.owner : l.partner < r.partner;
}

const HistoryRecord* find_record(const std::vector<HistoryRecord>& records, ParticleId owner,
                                 ParticleId partner) {
  HistoryRecord key{owner, partner, {}};
  auto it = std::lower_bound(records.begin(), records.end(), key, record_less);
  if (it == records.end() || it->owner != owner || it->partner != partner) return nullptr;
  return &*it;
}

} // namespace

void sort_owned_by_cell(Particles& p, const CellGrid& grid) {
  std::vector<CellIndex> key(p.n_owned);
  for (std::size_t i = 0; i < p.n_owned; ++i) key[i] = grid.index(grid.coords(p.x[i]));
  std::vector<std::size_t> order(p.n_owned);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) {
    return key[l] != key[r] ? key[l] < key[r] : p.id[l] < p.id[r];
  });
  p.permute(order);
}

void build_pair_list(const Particles& p, const CellGrid& grid, double skin, int n_species,
                     PairList& pairs) {
  const LocalBins bins(p, grid);
  std::vector<std::int32_t> a, b;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const auto& c = bins.cell[i];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> nc{c[0] + dx, c[1] + dy, c[2] + dz};
          if (!bins.contains(nc)) continue;
          for (std::int32_t j = bins.head[bins.local(nc)]; j >= 0; j = bins.next[j]) {
            const auto ju = static_cast<std::size_t>(j);
            if (ju == i) continue;
            const bool j_owned = ju < p.n_owned;
            if (j_owned && p.id[ju] < p.id[i]) continue; // found from j's side
            const double cut = p.radius[i] + p.radius[ju] + skin;
            if ((p.x[i] - p.x[ju]).squaredNorm() >= cut * cut) continue;
            const bool i_first = p.id[i] < p.id[ju];
            a.push_back(i_first ? static_cast<std::int32_t>(i) : j);
            b.push_back(i_first ? j : static_cast<std::int32_t>(i));
          }
        }
  }
  pairs.resize(a.size());
  pairs.a = std::move(a);
  pairs.b = std::move(b);
  for (std::size_t k = 0; k < pairs.size(); ++k)
    pairs.type[k] =
        static_cast<std::uint8_t>(p.species[pairs.a[k]] * n_species + p.species[pairs.b[k]]);
}

void build_wall_list(const Particles& p, const std::vector<WallSpec>& walls, double skin,
                     WallList& list) {
  list.particle.clear();
  list.wall.clear();
  list.offset.assign(p.n_owned + 1, 0);
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!wall_contact(walls[w].shape, p.x[i], p.radius[i] + skin)) continue;
      list.particle.push_back(static_cast<std::int32_t>(i));
      list.wall.push_back(static_cast<std::int32_t>(w));
    }
    list.offset[i + 1] = static_cast<std::int32_t>(list.particle.size());
  }
  const std::size_t n = list.particle.size();
  list.history.assign(n * static_cast<std::size_t>(list.history_stride), 0.0);
  list.touching.assign(n, 0);
  list.force.assign(n, Vec3::Zero());
  list.torque.assign(n, Vec3::Zero());
}

void build_gather_list(const Particles& p, const PairList& pairs, GatherList& gather) {
  gather.offset.assign(p.n_owned + 1, 0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (static_cast<std::size_t>(pairs.a[k]) < p.n_owned) ++gather.offset[pairs.a[k] + 1];
    if (static_cast<std::size_t>(pairs.b[k]) < p.n_owned) ++gather.offset[pairs.b[k] + 1];
  }
  for (std::size_t i = 0; i < p.n_owned; ++i) gather.offset[i + 1] += gather.offset[i];
  gather.pair.resize(static_cast<std::size_t>(gather.offset.back()));
  gather.is_a.resize(gather.pair.size());
  std::vector<std::int32_t> fill(gather.offset.begin(), gather.offset.end() - 1);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    for (int side = 0; side < 2; ++side) {
      const auto self = static_cast<std::size_t>(side == 0 ? pairs.a[k] : pairs.b[k]);
      if (self >= p.n_owned) continue;
      const std::int32_t slot = fill[self]++;
      gather.pair[slot] = static_cast<std::int32_t>(k);
      gather.is_a[slot] = side == 0 ? 1 : 0;
    }
  }
  // Ascending partner id within each particle: the summation order of design.md 2.3.
  struct Entry {
    ParticleId partner;
    std::int32_t pair;
    std::int8_t is_a;
  };
  std::vector<Entry> tmp;
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const auto begin = gather.offset[i], end = gather.offset[i + 1];
    tmp.clear();
    for (auto s = begin; s < end; ++s) {
      const auto k = static_cast<std::size_t>(gather.pair[s]);
      const ParticleId partner = gather.is_a[s] ? p.id[pairs.b[k]] : p.id[pairs.a[k]];
      tmp.push_back(Entry{partner, gather.pair[s], gather.is_a[s]});
    }
    std::sort(tmp.begin(), tmp.end(),
              [](const Entry& l, const Entry& r) { return l.partner < r.partner; });
    for (std::size_t q = 0; q < tmp.size(); ++q) {
      gather.pair[begin + static_cast<std::int32_t>(q)] = tmp[q].pair;
      gather.is_a[begin + static_cast<std::int32_t>(q)] = tmp[q].is_a;
    }
  }
}

void sort_records(std::vector<HistoryRecord>& records) {
  std::sort(records.begin(), records.end(), record_less);
}

std::vector<HistoryRecord> collect_history(const Particles& p, const PairList& pairs,
                                           const WallList& walls) {
  std::vector<HistoryRecord> out;
  const int hs = pairs.history_stride;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pairs.touching[k] || hs == 0) continue;
    HistoryRecord rec{};
    std::copy_n(&pairs.history[k * hs], hs, rec.value);
    const auto ia = static_cast<std::size_t>(pairs.a[k]), ib = static_cast<std::size_t>(pairs.b[k]);
    if (ia < p.n_owned) {
      rec.owner = p.id[ia];
      rec.partner = p.id[ib];
      out.push_back(rec);
    }
    if (ib < p.n_owned) {
      rec.owner = p.id[ib];
      rec.partner = p.id[ia];
      out.push_back(rec);
    }
  }
  const int ws = walls.history_stride;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    if (!walls.touching[k] || ws == 0) continue;
    HistoryRecord rec{};
    rec.owner = p.id[walls.particle[k]];
    rec.partner = wall_partner(walls.wall[k]);
    std::copy_n(&walls.history[k * ws], ws, rec.value);
    out.push_back(rec);
  }
  sort_records(out);
  return out;
}

void restore_history(const Particles& p, const std::vector<HistoryRecord>& records, PairList& pairs,
                     WallList& walls) {
  const int hs = pairs.history_stride;
  if (hs > 0) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto ia = static_cast<std::size_t>(pairs.a[k]),
                 ib = static_cast<std::size_t>(pairs.b[k]);
      const bool a_owned = ia < p.n_owned;
      const HistoryRecord* rec = a_owned ? find_record(records, p.id[ia], p.id[ib])
                                         : find_record(records, p.id[ib], p.id[ia]);
      if (rec) std::copy_n(rec->value, hs, &pairs.history[k * hs]);
    }
  }
  const int ws = walls.history_stride;
  if (ws > 0) {
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const HistoryRecord* rec =
          find_record(records, p.id[walls.particle[k]], wall_partner(walls.wall[k]));
      if (rec) std::copy_n(rec->value, ws, &walls.history[k * ws]);
    }
  }
}

} // namespace segdem
