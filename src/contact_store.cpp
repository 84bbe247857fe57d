#include "segdem/contact_store.hpp"

#include <algorithm>
#include <utility>

namespace segdem {

namespace {

bool record_less(const HistoryRecord& l, const HistoryRecord& r) {
  if (l.owner != r.owner) return l.owner < r.owner;
  if (l.partner != r.partner) return l.partner < r.partner;
  return l.element < r.element;
}

// The record of slot i's contact with (partner, element), or nullptr. A particle has a handful
// of records, so a scan beats any index.
const HistoryRecord* find(const ParticleRecords& r, std::size_t i, ParticleId partner,
                          std::int32_t element) {
  for (auto q = r.offset[i]; q < r.offset[i + 1]; ++q) {
    const HistoryRecord& h = r.records[static_cast<std::size_t>(q)];
    if (h.partner == partner && h.element == element) return &h;
  }
  return nullptr;
}

} // namespace

namespace {

// The copy of carry() for a width known at compile time: a few moves per contact, where
// std::copy_n with a run-time count calls memmove (a tenth of a settled bed's step).
template <std::size_t W>
void carry_fixed(const std::vector<std::int32_t>& touching, std::size_t t0, std::size_t t1,
                 const std::vector<std::int32_t>& slot, const double* hist, double* spare) {
  for (std::size_t t = t0; t < t1; ++t) {
    const std::int32_t s = slot[static_cast<std::size_t>(touching[t])];
    double* to = spare + t * W;
    if (s >= 0) {
      const double* from = hist + static_cast<std::size_t>(s) * W;
      for (std::size_t h = 0; h < W; ++h) to[h] = from[h];
    } else {
      for (std::size_t h = 0; h < W; ++h) to[h] = 0.0; // a contact that begins has no history
    }
  }
}

template <std::size_t... W>
void carry_any(std::size_t w, std::index_sequence<W...>, const std::vector<std::int32_t>& touching,
               std::size_t t0, std::size_t t1, const std::vector<std::int32_t>& slot,
               const double* hist, double* spare) {
  ((w == W + 1 ? carry_fixed<W + 1>(touching, t0, t1, slot, hist, spare) : void()), ...);
}

} // namespace

void ContactStore::carry(int w, const std::vector<std::int32_t>& touching, std::size_t t0,
                         std::size_t t1, const std::vector<std::int32_t>& slot,
                         const std::vector<double>& hist, std::vector<double>& spare) {
  const auto uw = static_cast<std::size_t>(w);
  if (spare.size() < t1 * uw) { // keeps its capacity from pass to pass
    reserve_gently(spare, t1 * uw);
    spare.resize(t1 * uw);
  }
  carry_any(uw, std::make_index_sequence<static_cast<std::size_t>(kMaxHistory)>{}, touching, t0, t1,
            slot, hist.data(), spare.data());
}

void ContactStore::finish(const std::vector<std::int32_t>& touching,
                          std::vector<std::int32_t>& slot, std::vector<std::int32_t>& holders,
                          std::vector<double>& hist, std::vector<double>& spare) {
  for (std::int32_t k : holders) slot[static_cast<std::size_t>(k)] = -1; // ended or moved
  for (std::size_t t = 0; t < touching.size(); ++t)
    slot[static_cast<std::size_t>(touching[t])] = static_cast<std::int32_t>(t);
  holders = touching;
  hist.swap(spare);
}

std::int32_t ContactStore::new_pair_slot() {
  const auto uw = static_cast<std::size_t>(width_);
  std::int32_t s;
  if (!pair_free_.empty()) {
    s = pair_free_.back();
    pair_free_.pop_back();
  } else {
    s = static_cast<std::int32_t>(pair_hist_.size() / uw);
    reserve_gently(pair_hist_, pair_hist_.size() + uw);
    pair_hist_.resize(pair_hist_.size() + uw);
  }
  return s;
}

void ContactStore::pair_begins(std::size_t k) {
  const auto uw = static_cast<std::size_t>(width_);
  const std::int32_t s = new_pair_slot();
  std::fill_n(&pair_hist_[static_cast<std::size_t>(s) * uw], uw, 0.0);
  pair_slot_[k] = s;
}

void ContactStore::order_pair_slots() {
  const auto uw = static_cast<std::size_t>(width_);
  std::vector<double> hist;
  reserve_gently(hist, pair_hist_.size() - pair_free_.size() * uw);
  for (std::int32_t& s : pair_slot_) {
    if (s < 0) continue;
    const auto from =
        pair_hist_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(s) * uw);
    s = static_cast<std::int32_t>(hist.size() / uw);
    hist.insert(hist.end(), from, from + static_cast<std::ptrdiff_t>(uw));
  }
  pair_hist_.swap(hist);
  pair_free_.clear();
}

void ContactStore::pair_ends(std::size_t k) {
  pair_free_.push_back(pair_slot_[k]);
  pair_slot_[k] = -1;
}

void ContactStore::select_walls(const std::vector<std::int32_t>& touching) {
  if (width_ == 0) return;
  reserve_gently(wall_spare_, touching.size() * static_cast<std::size_t>(width_));
  wall_spare_.resize(touching.size() * static_cast<std::size_t>(width_));
  carry(width_, touching, 0, touching.size(), wall_slot_, wall_hist_, wall_spare_);
  finish(touching, wall_slot_, wall_holders_, wall_hist_, wall_spare_);
}

// Appends owned slot i's records (pairs by its gather order, then walls) to `out`.
void ContactStore::append_records(const Particles& p, const PairList& pairs,
                                  const GatherList& gather, const WallList& walls, std::size_t i,
                                  std::vector<HistoryRecord>& out) const {
  const std::size_t n = p.n_owned;
  // Lists of an earlier particle set (cleared since the last change) hold nothing. The store's
  // own slots, not the pass's touching indices: they are the same after a force pass, and stay
  // right after a re-listing renumbered the candidates.
  const bool have_pairs = gather.offset.size() == n + 1 && !pair_slot_.empty();
  const bool have_walls = walls.offset.size() == n + 1;
  const auto slot_of = [](const std::vector<std::int32_t>& slot, std::int32_t k) {
    return static_cast<std::size_t>(k) < slot.size() ? slot[static_cast<std::size_t>(k)] : -1;
  };
  const auto uw = static_cast<std::size_t>(width_);
  HistoryRecord rec{};
  rec.owner = p.id[i];
  if (have_pairs) {
    for (auto s = gather.offset[i]; s < gather.offset[i + 1]; ++s) {
      const std::int32_t e = gather.entry[static_cast<std::size_t>(s)];
      const std::int32_t c = GatherList::candidate_of(e);
      const std::int32_t tt = slot_of(pair_slot_, c);
      if (tt < 0) continue;
      const auto t = static_cast<std::size_t>(tt);
      const auto k = static_cast<std::size_t>(c);
      rec.partner = p.id[static_cast<std::size_t>(GatherList::is_a(e) ? pairs.b[k] : pairs.a[k])];
      rec.element = 0;
      std::copy_n(&pair_hist_[t * uw], uw, rec.value);
      out.push_back(rec);
    }
  }
  if (have_walls) {
    for (auto k = walls.offset[i]; k < walls.offset[i + 1]; ++k) {
      const std::int32_t t = slot_of(wall_slot_, k);
      if (t < 0) continue;
      rec.partner = wall_partner(walls.wall[static_cast<std::size_t>(k)]);
      rec.element = walls.element[static_cast<std::size_t>(k)];
      std::copy_n(&wall_hist_[static_cast<std::size_t>(t) * uw], uw, rec.value);
      out.push_back(rec);
    }
  }
}

ParticleRecords ContactStore::collect(const Particles& p, const PairList& pairs,
                                      const GatherList& gather, const WallList& walls) const {
  ParticleRecords out;
  const std::size_t n = p.n_owned;
  out.offset.assign(n + 1, 0);
  if (width_ == 0) return out;
  const std::size_t held = pair_hist_.size() / static_cast<std::size_t>(width_) - pair_free_.size();
  out.records.reserve(2 * held + wall_holders_.size()); // both owned ends, at most
  for (std::size_t i = 0; i < n; ++i) {
    append_records(p, pairs, gather, walls, i, out.records);
    out.offset[i + 1] = static_cast<std::int32_t>(out.records.size());
  }
  return out;
}

ParticleRecords ContactStore::records_of(const Particles& p, const PairList& pairs,
                                         const GatherList& gather, const WallList& walls,
                                         const std::vector<std::int32_t>& slots) const {
  ParticleRecords out;
  for (std::int32_t i : slots) {
    if (width_ > 0)
      append_records(p, pairs, gather, walls, static_cast<std::size_t>(i), out.records);
    out.offset.push_back(static_cast<std::int32_t>(out.records.size()));
  }
  return out;
}

void ContactStore::stash(const Particles& p, const PairList& pairs, const GatherList& gather,
                         const WallList& walls) {
  if (stashed_) return;
  stash_ = collect(p, pairs, gather, walls);
  stashed_ = true;
}

void ContactStore::stash_records(const Particles& p, const std::vector<HistoryRecord>& records) {
  std::vector<std::pair<ParticleId, std::int32_t>> slot_of(p.n_owned);
  for (std::size_t i = 0; i < p.n_owned; ++i) slot_of[i] = {p.id[i], static_cast<std::int32_t>(i)};
  std::sort(slot_of.begin(), slot_of.end());
  std::vector<std::int32_t> owner_slot(records.size(), -1);
  stash_.offset.assign(p.n_owned + 1, 0);
  for (std::size_t r = 0; r < records.size(); ++r) {
    const auto it = std::lower_bound(slot_of.begin(), slot_of.end(),
                                     std::make_pair(records[r].owner, std::int32_t{-1}));
    if (it == slot_of.end() || it->first != records[r].owner) continue; // owned elsewhere
    owner_slot[r] = it->second;
    ++stash_.offset[static_cast<std::size_t>(it->second) + 1];
  }
  for (std::size_t i = 0; i < p.n_owned; ++i) stash_.offset[i + 1] += stash_.offset[i];
  stash_.records.resize(static_cast<std::size_t>(stash_.offset.back()));
  std::vector<std::int32_t> fill(stash_.offset.begin(), stash_.offset.end() - 1);
  for (std::size_t r = 0; r < records.size(); ++r)
    if (owner_slot[r] >= 0)
      stash_.records[static_cast<std::size_t>(fill[static_cast<std::size_t>(owner_slot[r])]++)] =
          records[r];
  for (std::size_t i = 0; i < p.n_owned; ++i) // any file order: ascending partner, as attach needs
    std::sort(stash_.records.begin() + stash_.offset[i],
              stash_.records.begin() + stash_.offset[i + 1], record_less);
  stashed_ = true;
}

void ContactStore::attach(const Particles& p, const PairList& pairs, const GatherList& gather,
                          const WallList& walls) {
  const auto uw = static_cast<std::size_t>(width_);
  pair_slot_.assign(pairs.size(), -1);
  wall_slot_.assign(walls.size(), -1);
  pair_free_.clear();
  wall_holders_.clear();
  pair_hist_.clear();
  wall_hist_.clear();
  if (width_ > 0 && stashed_) {
    const auto take = [&](std::size_t k, const HistoryRecord& rec) {
      pair_slot_[k] = static_cast<std::int32_t>(pair_hist_.size() / uw);
      pair_hist_.insert(pair_hist_.end(), rec.value, rec.value + uw);
    };
    // A pair's record comes from its `a` end when a is owned here, else from b. Each owned
    // particle's candidates (gather order) and its records both run in ascending partner id
    // (collect() writes them so, stash_records() sorts them), so one merge walk pairs them up.
    for (std::size_t i = 0; i < p.n_owned; ++i) {
      auto r = stash_.offset[i];
      const auto r_end = stash_.offset[i + 1];
      for (auto s = gather.offset[i]; s < gather.offset[i + 1] && r < r_end; ++s) {
        const std::int32_t e = gather.entry[static_cast<std::size_t>(s)];
        const auto k = static_cast<std::size_t>(GatherList::candidate_of(e));
        const bool i_is_a = GatherList::is_a(e);
        if (!i_is_a && static_cast<std::size_t>(pairs.a[k]) < p.n_owned) continue; // a's
        const ParticleId partner = p.id[static_cast<std::size_t>(i_is_a ? pairs.b[k] : pairs.a[k])];
        while (r < r_end && stash_.records[static_cast<std::size_t>(r)].partner < partner) ++r;
        if (r < r_end && stash_.records[static_cast<std::size_t>(r)].partner == partner &&
            stash_.records[static_cast<std::size_t>(r)].element == 0)
          take(k, stash_.records[static_cast<std::size_t>(r)]);
      }
    }
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const HistoryRecord* rec = find(stash_, static_cast<std::size_t>(walls.particle[k]),
                                      wall_partner(walls.wall[k]), walls.element[k]);
      if (!rec) continue;
      wall_slot_[k] = static_cast<std::int32_t>(wall_holders_.size());
      wall_holders_.push_back(static_cast<std::int32_t>(k));
      wall_hist_.insert(wall_hist_.end(), rec->value, rec->value + uw);
    }
  }
  stash_ = ParticleRecords{}; // give the memory back: records exist only during a rebuild
  stashed_ = false;
  if (width_ > 0) order_pair_slots(); // taken in gather order above
}

void ContactStore::begin_relist(const Particles& p, const PairList& pairs,
                                const std::vector<std::int32_t>& new_of_old) {
  set_aside_.clear();
  if (width_ == 0) return;
  std::size_t kept = 0;
  for (std::int32_t k : new_of_old) kept += k >= 0 ? 1 : 0;
  std::vector<std::int32_t> slot(kept, -1);
  for (std::size_t k = 0; k < pair_slot_.size() && k < new_of_old.size(); ++k) {
    const std::int32_t s = pair_slot_[k];
    if (s < 0) continue;
    if (new_of_old[k] >= 0) {
      slot[static_cast<std::size_t>(new_of_old[k])] = s;
    } else {
      set_aside_.push_back({p.id[static_cast<std::size_t>(pairs.a[k])],
                            p.id[static_cast<std::size_t>(pairs.b[k])], s});
    }
  }
  std::sort(set_aside_.begin(), set_aside_.end(), [](const SetAside& l, const SetAside& r) {
    return l.a != r.a ? l.a < r.a : l.b < r.b;
  });
  pair_slot_ = std::move(slot);
}

namespace {
bool set_aside_less(ParticleId la, ParticleId lb, ParticleId ra, ParticleId rb) {
  return la != ra ? la < ra : lb < rb;
}
} // namespace

void ContactStore::take_set_aside(const std::vector<HistoryRecord>& received) {
  if (width_ == 0) return;
  const auto uw = static_cast<std::size_t>(width_);
  const std::size_t own = set_aside_.size(); // sorted by begin_relist
  for (const HistoryRecord& r : received) {
    if (r.partner < 0) {
      wall_set_aside_.push_back(r);
      continue;
    }
    const ParticleId a = std::min(r.owner, r.partner), b = std::max(r.owner, r.partner);
    const auto end = set_aside_.begin() + static_cast<std::ptrdiff_t>(own);
    const auto it = std::lower_bound(
        set_aside_.begin(), end, SetAside{a, b, 0},
        [](const SetAside& l, const SetAside& x) { return set_aside_less(l.a, l.b, x.a, x.b); });
    if (it != end && it->a == a && it->b == b) continue; // this rank held the same bits
    const std::int32_t s = new_pair_slot();
    std::copy_n(r.value, uw, &pair_hist_[static_cast<std::size_t>(s) * uw]);
    set_aside_.push_back({a, b, s});
  }
  std::sort(set_aside_.begin(), set_aside_.end(), [](const SetAside& l, const SetAside& r) {
    return set_aside_less(l.a, l.b, r.a, r.b);
  });
  std::sort(wall_set_aside_.begin(), wall_set_aside_.end(), record_less);
}

void ContactStore::end_relist(const Particles& p, const PairList& pairs, std::size_t first_new,
                              const WallList& walls,
                              const std::vector<std::int32_t>& wall_old_of_new) {
  if (width_ == 0) return;
  reserve_gently(pair_slot_, pairs.size());
  pair_slot_.resize(pairs.size(), -1);
  for (std::size_t k = first_new; k < pairs.size() && !set_aside_.empty(); ++k) {
    const SetAside key{p.id[static_cast<std::size_t>(pairs.a[k])],
                       p.id[static_cast<std::size_t>(pairs.b[k])], 0};
    const auto it = std::lower_bound(
        set_aside_.begin(), set_aside_.end(), key,
        [](const SetAside& l, const SetAside& r) { return l.a != r.a ? l.a < r.a : l.b < r.b; });
    if (it != set_aside_.end() && it->a == key.a && it->b == key.b) {
      pair_slot_[k] = it->slot;
      it->slot = -1; // taken
    }
  }
  set_aside_.clear(); // the rest are no candidates any more, so they cannot touch
  order_pair_slots(); // and frees their slots
  std::vector<std::int32_t> wall_slot(wall_old_of_new.size(), -1);
  wall_holders_.clear();
  for (std::size_t k = 0; k < wall_old_of_new.size(); ++k) {
    const std::int32_t old = wall_old_of_new[k];
    if (old < 0 || static_cast<std::size_t>(old) >= wall_slot_.size()) continue;
    wall_slot[k] = wall_slot_[static_cast<std::size_t>(old)];
    if (wall_slot[k] >= 0) wall_holders_.push_back(static_cast<std::int32_t>(k));
  }
  // Wall contacts of particles handed to this rank: their history came with them.
  const auto uw = static_cast<std::size_t>(width_);
  for (std::size_t k = 0; k < wall_old_of_new.size() && !wall_set_aside_.empty(); ++k) {
    if (wall_slot[k] >= 0) continue;
    HistoryRecord key{};
    key.owner = p.id[static_cast<std::size_t>(walls.particle[k])];
    key.partner = wall_partner(walls.wall[k]);
    key.element = walls.element[k];
    const auto it =
        std::lower_bound(wall_set_aside_.begin(), wall_set_aside_.end(), key, record_less);
    if (it == wall_set_aside_.end() || record_less(key, *it)) continue;
    wall_slot[k] = static_cast<std::int32_t>(wall_hist_.size() / uw);
    reserve_gently(wall_hist_, wall_hist_.size() + uw);
    wall_hist_.insert(wall_hist_.end(), it->value, it->value + uw);
    wall_holders_.push_back(static_cast<std::int32_t>(k));
  }
  wall_set_aside_.clear();
  wall_slot_ = std::move(wall_slot);
}

std::vector<HistoryRecord> ContactStore::records(const Particles& p, const PairList& pairs,
                                                 const GatherList& gather,
                                                 const WallList& walls) const {
  std::vector<HistoryRecord> out =
      stashed_ ? stash_.records : collect(p, pairs, gather, walls).records;
  std::sort(out.begin(), out.end(), record_less); // the same file on any rank count
  return out;
}

std::size_t ContactStore::bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(pair_slot_) + b(wall_slot_) + b(pair_free_) + b(wall_holders_) + b(pair_hist_) +
         b(wall_hist_) + b(wall_spare_) + b(stash_.offset) + b(stash_.records);
}

} // namespace segdem
