#include "segdem/simulation.hpp"

#include "segdem/force_pass.hpp"
#include "segdem/handover.hpp"
#include "segdem/neighbor.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/relist.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace segdem {

namespace {

// The spins of the [init] particles, sorted by id.
std::vector<std::pair<ParticleId, Vec3>> spins_by_id(const InitSpec& init) {
  std::vector<std::pair<ParticleId, Vec3>> out;
  for (const InitParticle& ip : init.particles) out.emplace_back(ip.id, ip.omega);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

} // namespace

CellGrid engine_grid(const Scene& s) {
  return CellGrid(s.domain_lo, s.domain_hi, cell_edge(s));
}

Simulation::Simulation(const Scene& scene, const Comm& comm)
    : scene_(scene), comm_(comm), materials_(scene), law_(make_contact_law(scene.contact)),
      dec_(Decomposition::horizontal_slabs(engine_grid(scene), comm.size())),
      halo_(dec_, comm.rank(), ghost_fields(law_)), balancer_(scene.balance),
      store_(history_size(law_)), feed_(scene, materials_) {
  kernel_ = choose_pair_kernel(true, kernel_note_);
  allowance_.half_skin = 0.5 * scene.neighbor.skin;
  allowance_.dt = scene.time.dt;
  const Vec3 edge = dec_.grid().cell_edge();
  allowance_.cell_edge = edge.minCoeff();
  double r_min = std::numeric_limits<double>::infinity();
  for (const SpeciesSpec& sp : scene.species) {
    allowance_.r_max = std::max(allowance_.r_max, 0.5 * sp.diameter);
    r_min = std::min(r_min, 0.5 * sp.diameter);
  }
  max_allowance_ = allowance_.max_cap(r_min);
  std::vector<NewParticle> initial;
  // [init] particles keep their ids; explicit, packed and fed particles number on after them.
  for (const InitParticle& ip : scene.init.particles) {
    initial.push_back(NewParticle{ip.id, ip.species, ip.position, ip.velocity});
    next_id_ = std::max(next_id_, ip.id + 1);
  }
  const ParticleId first_explicit = next_id_;
  for (const ParticleSpec& ps : scene.particles) {
    initial.push_back(NewParticle{next_id_++, ps.species, ps.position, ps.velocity});
  }
  if (scene.pack.enabled) {
    std::vector<Obstacle> existing;
    for (const NewParticle& n : initial)
      existing.push_back(Obstacle{n.x, materials_.species(n.species).radius});
    std::vector<NewParticle> packed = pack_particles(scene, materials_, existing, next_id_);
    pack_shortfall_ = scene.pack.count - static_cast<std::int64_t>(packed.size());
    initial.insert(initial.end(), packed.begin(), packed.end());
  }
  insert(initial);
  // Initial and explicit particles may carry a spin.
  const std::vector<std::pair<ParticleId, Vec3>> init_spin = spins_by_id(scene.init);
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    const ParticleId id = p_.id[i];
    const auto k = static_cast<std::size_t>(id - first_explicit);
    if (id >= first_explicit && k < scene.particles.size()) p_.omega[i] = scene.particles[k].omega;
    const auto it = std::lower_bound(init_spin.begin(), init_spin.end(), id,
                                     [](const auto& e, ParticleId key) { return e.first < key; });
    if (id < first_explicit && it != init_spin.end() && it->first == id) p_.omega[i] = it->second;
  }
}

std::int64_t Simulation::steps_total() const {
  return static_cast<std::int64_t>(std::llround(scene_.time.duration / scene_.time.dt));
}

void Simulation::clear_lists() {
  pairs_.clear();
  touch_.forget_candidates();
  walls_ = WallList{};
  gather_ = GatherList{};
}

// Keeps the new particles whose cells this rank owns; every rank saw the same list. The
// contact history is taken out of the lists first (they index particle slots, which change
// here); the rebuild that follows every insertion puts it back by partner id.
void Simulation::insert(const std::vector<NewParticle>& fresh) {
  if (fresh.empty()) return; // every rank saw the same empty list: nothing changes, no rebuild
  if (!rebuild_pending_) {   // the lists are current: extend them
    insert_into_lists(fresh);
    return;
  }
  const CellGrid& grid = dec_.grid();
  store_.stash(p_, pairs_, gather_, walls_);
  p_.drop_ghosts();
  clear_lists();
  for (const NewParticle& n : fresh) {
    const auto c = grid.coords(n.x);
    if (!grid.inside(c)) {
      throw std::runtime_error("inserted particle " + std::to_string(n.id) +
                               " lies outside the domain box");
    }
    if (dec_.owner(grid.index(c)) != comm_.rank()) continue;
    const SpeciesConstants& s = materials_.species(n.species);
    p_.push_back(n.id, n.species, s.radius, s.mass, n.x, n.v, Vec3::Zero());
    store_.stashed().add_empty();
    // A new particle touches nothing (placements never overlap), so its first half-kick
    // feels gravity alone.
    p_.f.back() = s.mass * scene_.gravity;
  }
  p_.n_owned = p_.size();
  expected_ += static_cast<std::int64_t>(fresh.size());
  rebuild_pending_ = true;
}

// Adds new particles to the current lists instead of rebuilding them: a falling stream is fed
// every few steps, and a rebuild for each event would dominate the run. Every rank inserts the
// same particles: owned ones go after the owned range, ghosts (of cells next to this rank's)
// at the end, and both sides extend the halo plan in insertion order. A new particle n gets its
// own allowance a_n and candidates with everything closer than r_n + r_j + a_n + 2 A, A the
// largest allowance: any other particle j has moved d_j <= a_j <= A since its lists were made
// and may move a_j more, so no unlisted pair can touch before the next rebuild. A particle not
// visible here (beyond the ghost layer) is at least a cell edge away from n's cell and cannot
// reach it within a_n + a_j either (AllowanceRule).
void Simulation::insert_into_lists(const std::vector<NewParticle>& fresh) {
  if (halo_.poisons_unlisted()) { // (tests) the new particles are listed against every copy
    std::string stale;
    for (std::size_t g = p_.n_owned; g < p_.size() && stale.empty(); ++g)
      if (!p_.x[g].allFinite())
        stale = "a feed event reads copy " + std::to_string(p_.id[g]) + " on rank " +
                std::to_string(comm_.rank()) + ", which the last halo refresh did not ship";
    // Every rank inserts here: all stop together, not only the one that saw it.
    const Comm::Failure f = comm_.first_failure(stale.empty() ? 0 : 1, stale);
    if (f.code != 0) throw std::logic_error(f.message);
  }
  const CellGrid& grid = dec_.grid();
  const int me = comm_.rank();
  std::vector<const NewParticle*> owned, ghosts;
  std::vector<int> ghost_owner;
  for (const NewParticle& n : fresh) {
    const auto c = grid.coords(n.x);
    if (!grid.inside(c)) {
      throw std::runtime_error("inserted particle " + std::to_string(n.id) +
                               " lies outside the domain box");
    }
    const int o = dec_.owner(grid.index(c));
    if (o == me) {
      owned.push_back(&n);
      continue;
    }
    bool near_me = false;
    grid.for_each_neighbor(c, [&](CellIndex nc) { near_me = near_me || dec_.owner(nc) == me; });
    if (near_me) {
      ghosts.push_back(&n);
      ghost_owner.push_back(o);
    }
  }
  auto append = [&](const NewParticle& n) {
    const SpeciesConstants& s = materials_.species(n.species);
    p_.push_back(n.id, n.species, s.radius, s.mass, n.x, n.v, Vec3::Zero());
    p_.f.back() = s.mass * scene_.gravity; // touches nothing yet: gravity alone
  };
  // Owned: appended, then rotated in front of the ghosts, whose slots move up by k.
  const std::size_t n0 = p_.n_owned, k = owned.size();
  for (const NewParticle* n : owned) append(*n);
  if (k > 0) {
    p_.own_last(k);
    const auto shift = static_cast<std::int32_t>(k);
    for (std::int32_t& a : pairs_.a)
      if (static_cast<std::size_t>(a) >= n0) a += shift;
    for (std::int32_t& b : pairs_.b)
      if (static_cast<std::size_t>(b) >= n0) b += shift;
    halo_.shift_ghosts(shift);
  }
  std::vector<std::int32_t> fresh_slots;
  for (std::size_t q = 0; q < k; ++q) {
    const auto slot = static_cast<std::int32_t>(n0 + q);
    fresh_slots.push_back(slot);
    for (int o : ranks_around(grid.coords(owned[q]->x))) halo_.add_send(o, slot);
  }
  for (std::size_t q = 0; q < ghosts.size(); ++q) {
    append(*ghosts[q]);
    const auto slot = static_cast<std::int32_t>(p_.size() - 1);
    fresh_slots.push_back(slot);
    halo_.add_recv(ghost_owner[q], slot);
  }
  // Allowances by slot: the owned new ones go in before the ghosts, the new ghosts at the end.
  std::vector<double> owned_allow;
  double gap = 0;
  for (std::int32_t q : fresh_slots) {
    const auto i = static_cast<std::size_t>(q);
    const double a = allowance_(p_.v[i].norm(), p_.radius[i]);
    gap = std::max(gap, a + 2 * max_allowance_);
    if (i < p_.n_owned)
      owned_allow.push_back(a); // owned slots n0.. in order
    else
      allow_.push_back(a);
  }
  allow_.insert(allow_.begin() + static_cast<long>(n0), owned_allow.begin(), owned_allow.end());
  // The gather list takes the new candidates in, each particle's partner order kept.
  const std::size_t first_new = pairs_.size();
  add_pairs_of_new(p_, fresh_slots, gap, allowance_.r_max, materials_.n_species(), pairs_);
  extend_gather_list(p_, pairs_, first_new, gather_);
  for (std::size_t i = n0; i < p_.n_owned; ++i) {
    append_wall_candidates(p_, i, scene_.walls, 2 * allow_[i], walls_);
    walls_.offset.push_back(static_cast<std::int32_t>(walls_.size()));
  }
  store_.grow(pairs_.size(), walls_.size());
  expected_ += static_cast<std::int64_t>(fresh.size());
  ++list_insertions_;
  reselect_ghosts_ = true;
}

void Simulation::feed_event() {
  Vec3 lo, hi;
  feed_.region_box(lo, hi);
  double r_max = 0;
  for (int k = 0; k < materials_.n_species(); ++k)
    r_max = std::max(r_max, materials_.species(k).radius);
  lo.array() -= r_max;
  hi.array() += r_max;
  std::vector<Obstacle> mine;
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    const Vec3& x = p_.x[i];
    if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all())
      mine.push_back(Obstacle{x, p_.radius[i]});
  }
  const std::vector<Obstacle> all = comm_.all_gather_v(mine);
  FeedEventReport report;
  insert(feed_.run_event(time(), all, next_id_, report));
}

void Simulation::kick_drift() {
  const double dt = scene_.time.dt, h = 0.5 * dt;
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    p_.v[i] += (h / p_.mass[i]) * p_.f[i];
    p_.omega[i] += (h / p_.inertia[i]) * p_.torque[i];
    p_.x[i] += dt * p_.v[i];
  }
}

void Simulation::kick() {
  const double h = 0.5 * scene_.time.dt;
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    p_.v[i] += (h / p_.mass[i]) * p_.f[i];
    p_.omega[i] += (h / p_.inertia[i]) * p_.torque[i];
  }
}

// One collective every step, whatever this rank knows: a pending rebuild asks for a full one,
// so no rank can skip the reduction the others enter. A particle beyond its allowance (a mover)
// asks for a re-listing of the movers when it can follow there (follows_at_relist: within its
// rank, with copies sent and dropped, or handed to the owner of its new cell), else for a full
// rebuild. Which of the two happens never changes a result, only the cost.
Simulation::ListUpdate Simulation::list_update_due() const {
  std::int64_t local =
      static_cast<std::int64_t>(rebuild_pending_ ? ListUpdate::Full : ListUpdate::None);
  if (!rebuild_pending_) {
    // The ghosts' allowances are recomputed from their velocities: they must be current.
    const bool can_relist =
        relisting_ && (halo_.neighbor_ranks().empty() || ghost_fields(law_).velocity);
    std::size_t movers = 0;
    for (std::size_t i = 0; i < p_.n_owned; ++i) {
      if ((p_.x[i] - p_.x_rebuild[i]).squaredNorm() - allow_[i] * allow_[i] <= 0) continue;
      ++movers;
      if (!p_.x[i].allFinite()) { // a full rebuild's check names it (no cell to look up)
        local = static_cast<std::int64_t>(ListUpdate::Full);
        continue;
      }
      const bool follows = can_relist && follows_at_relist(i);
      local = std::max(local,
                       static_cast<std::int64_t>(follows ? ListUpdate::Movers : ListUpdate::Full));
    }
    // Many movers, or a long unsorted tail of re-listed pairs: a full rebuild is as cheap.
    // (A few dozen movers re-list cheaply however few particles a rank holds.)
    if (movers > p_.n_owned / 16 + 32 || pairs_.size() - pairs_.by_lower_slot > pairs_.size() / 4)
      local = std::max(local,
                       static_cast<std::int64_t>(movers > 0 ? ListUpdate::Full : ListUpdate::None));
  }
  return static_cast<ListUpdate>(comm_.max(local)); // one global decision
}

// The ranks that own cell c or a cell next to it: where a particle of c is, owned or copied.
std::vector<int> Simulation::holders(const std::array<int, 3>& c) const {
  std::vector<int> r{dec_.owner(dec_.grid().index(c))};
  dec_.grid().for_each_neighbor(c, [&](CellIndex n) {
    const int o = dec_.owner(n);
    if (std::find(r.begin(), r.end(), o) == r.end()) r.push_back(o);
  });
  std::sort(r.begin(), r.end());
  return r;
}

// The other ranks that own a cell next to cell c, one of this rank's: where the halo sends a
// particle of c.
std::vector<int> Simulation::ranks_around(const std::array<int, 3>& c) const {
  std::vector<int> r = holders(c);
  std::erase(r, comm_.rank());
  return r;
}

// Called on every rank when the global count is off: names the ids owned twice or by nobody.
std::string Simulation::ownership_report(std::int64_t n) const {
  std::vector<ParticleId> ids(p_.id.begin(), p_.id.begin() + static_cast<long>(p_.n_owned));
  std::vector<ParticleId> all = comm_.all_gather_v(ids);
  std::sort(all.begin(), all.end());
  std::string twice, none;
  int shown_twice = 0, shown_none = 0;
  ParticleId expect = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (k > 0 && all[k] == all[k - 1]) {
      if (shown_twice++ < 10) twice += " " + std::to_string(all[k]);
      continue;
    }
    for (; expect < all[k]; ++expect)
      if (shown_none++ < 10) none += " " + std::to_string(expect);
    expect = all[k] + 1;
  }
  for (; expect < next_id_; ++expect)
    if (shown_none++ < 10) none += " " + std::to_string(expect);
  std::string msg = "particle count " + std::to_string(n) + " differs from the " +
                    std::to_string(expected_) + " inserted, at step " + std::to_string(step_);
  if (!twice.empty()) msg += "; owned by two ranks:" + twice;
  if (!none.empty()) msg += "; owned by no rank:" + none;
  msg += " (a bug in migration or insertion: please report it with the deck)\n";
  return comm_.is_root() ? msg : std::string();
}

// The history goes into per-particle records first (the store keeps them aligned with the
// owned slots while migration and sorting move particles), then onto the new lists.
void Simulation::rebuild() {
  {
    ScopedPhase t(timers_, Phase::Migrate);
    store_.stash(p_, pairs_, gather_, walls_);
    p_.drop_ghosts();
    clear_lists();
    check_particles(comm_, dec_.grid(), p_, step_, scene_.time.dt, scene_.neighbor.skin);
    migrated_ = migrate(comm_, dec_, p_, store_.stashed());
    const std::int64_t n = comm_.sum(static_cast<std::int64_t>(p_.n_owned));
    if (n != expected_) throw LostParticleError(ownership_report(n));
    // Re-sort only when a tenth of the particles are out of cell order: the order is for
    // cache locality only and no result depends on it.
    sort_owned_by_cell(p_, dec_.grid(), store_.stashed(), 0.1);
  }
  {
    ScopedPhase t(timers_, Phase::GhostBuild);
    halo_.rebuild(comm_, dec_, p_);
  }
  ScopedPhase t(timers_, Phase::Lists);
  // Owned and ghosts: reference positions and allowances are the same function of the same
  // bits on the owner and on every copy, so a re-listing finds the same movers everywhere.
  for (std::size_t i = 0; i < p_.size(); ++i) p_.x_rebuild[i] = p_.x[i];
  allow_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) allow_[i] = allowance_(p_.v[i].norm(), p_.radius[i]);
  build_pair_list(p_, allow_, allowance_.half_skin, materials_.n_species(), pairs_);
  build_wall_list(p_, scene_.walls, allow_, walls_);
  build_gather_list(p_, pairs_, gather_);
  store_.attach(p_, pairs_, gather_, walls_);
  ++rebuilds_;
  rebuild_pending_ = false;
  reselect_ghosts_ = true;
}

// Whether two cells are the same or neighbours. A particle that crossed more than one cell since
// its reference position is left to a full rebuild, whose check reports it as lost.
bool Simulation::next_cells(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  for (int d = 0; d < 3; ++d)
    if (a[d] - b[d] > 1 || b[d] - a[d] > 1) return false;
  return true;
}

// Whether owned particle i can take a new reference position at a re-listing: it is still in
// its cell; or it moved to a neighbouring cell of this rank (relist_movers sends a copy to
// each rank around the new cell but not the old, and drops the copy on each rank around the
// old cell but not the new); or it moved to a neighbouring cell of another rank and the ranks
// holding the neighbourhoods of both cells are the same (relist_movers hands it to the new
// cell's owner, which holds a copy of it; every other holder keeps its copy). Anything else
// needs a full rebuild. So a particle's copies are always on exactly the ranks around its
// reference cell, and its owner is the owner of that cell.
bool Simulation::follows_at_relist(std::size_t i) const {
  const CellGrid& grid = dec_.grid();
  const auto from = grid.coords(p_.x_rebuild[i]), to = grid.coords(p_.x[i]);
  if (from == to) return true;
  if (i >= p_.n_owned || !next_cells(from, to) || !grid.inside(to)) return false;
  if (dec_.owner(grid.index(to)) != comm_.rank()) return holders(from) == holders(to);
  return true;
}

// The owners decide: each rank takes its movers (list_update_due() checked that they can
// follow) and the owned particles half way through their allowance that can follow too (each
// falling particle would otherwise ask for its own re-listing, and a stream of a few hundred
// would re-list every step), and tells their copies (Halo::relist_exchange), sending a copy
// to a rank a particle came next to and handing a particle that came into another rank's cell
// to that rank, with its history. All of them, owned and ghosts, get a new reference position
// and allowance (the same function of the same bits everywhere) and their candidates are found
// again; everything else stays.
void Simulation::relist_movers() {
  ScopedPhase t(timers_, Phase::Lists);
  const CellGrid& grid = dec_.grid();
  std::vector<std::uint8_t> is_mover(p_.n_owned, 0);
  std::vector<std::pair<int, std::int32_t>> copies, drops;
  std::vector<Halo::Handover> handovers;
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    const double d2 = (p_.x[i] - p_.x_rebuild[i]).squaredNorm(), a2 = allow_[i] * allow_[i];
    if (4 * d2 <= a2 || !follows_at_relist(i)) continue; // (a mover beyond it always follows)
    is_mover[i] = 1;
    const auto from = grid.coords(p_.x_rebuild[i]), to = grid.coords(p_.x[i]);
    if (from == to) continue;
    if (const int owner = dec_.owner(grid.index(to)); owner != comm_.rank()) {
      handovers.push_back({static_cast<std::int32_t>(i), owner});
      continue;
    }
    const std::vector<int> before = ranks_around(from), after = ranks_around(to);
    for (int r : after)
      if (!std::binary_search(before.begin(), before.end(), r))
        copies.emplace_back(r, static_cast<std::int32_t>(i));
    for (int r : before)
      if (!std::binary_search(after.begin(), after.end(), r))
        drops.emplace_back(r, static_cast<std::int32_t>(i));
  }
  std::vector<std::int32_t> leaving;
  for (const Halo::Handover& h : handovers) leaving.push_back(h.slot);
  const ParticleRecords records = store_.records_of(p_, pairs_, gather_, walls_, leaving);
  Halo::RelistIn got =
      halo_.relist_exchange(comm_, p_, is_mover, copies, drops, handovers, records);
  owners_learned_ += static_cast<std::int64_t>(got.new_owner.size());
  copies_sent_ += static_cast<std::int64_t>(copies.size());
  copies_dropped_ += static_cast<std::int64_t>(drops.size());
  handovers_ += static_cast<std::int64_t>(handovers.size());
  for (const HistoryRecord& r : records.records) ++(r.partner < 0 ? handed_wall_ : handed_pair_);
  is_mover.resize(p_.size(), 0);
  for (std::int32_t g : got.flagged) is_mover[static_cast<std::size_t>(g)] = 1;
  allow_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (!is_mover[i]) continue;
    p_.x_rebuild[i] = p_.x[i];
    allow_[i] = allowance_(p_.v[i].norm(), p_.radius[i]);
  }
  const std::vector<std::int32_t> new_of_old = kept_pairs(is_mover, pairs_);
  store_.begin_relist(p_, pairs_, new_of_old);
  drop_pairs(new_of_old, pairs_);
  remap_gather_list(new_of_old, gather_);
  store_.take_set_aside(got.records);
  std::optional<std::vector<std::int32_t>> wall_of_reordered; // set when the slots moved
  const bool reorder =
      !leaving.empty() || !got.arrivals.empty() || !got.new_owner.empty() || !got.dropped.empty();
  if (reorder) wall_of_reordered = hand_over(leaving, handovers, got, is_mover);
  std::vector<std::int32_t> movers;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (is_mover[i]) movers.push_back(static_cast<std::int32_t>(i));
  const std::size_t first_new = pairs_.size();
  add_pairs_of_movers(p_, allow_, movers, is_mover, materials_.n_species(), pairs_);
  extend_gather_list(p_, pairs_, first_new, gather_);
  std::vector<std::int32_t> wall_old_of_new;
  relist_walls(p_, scene_.walls, allow_, is_mover, walls_, wall_old_of_new);
  if (wall_of_reordered)
    for (std::int32_t& k : wall_old_of_new)
      if (k >= 0) k = (*wall_of_reordered)[static_cast<std::size_t>(k)];
  store_.end_relist(p_, pairs_, first_new, walls_, wall_old_of_new);
  halo_.check_plan(comm_, p_, check_copies_);
  ++relists_;
  reselect_ghosts_ = true;
  if (check_copies_) check_copies();
}

// The invariant re-listings keep, checked from scratch (tests): every particle is owned by
// the owner of its reference cell, and its copies are on exactly the other ranks around that
// cell, each with the owner's reference position and allowance, bit for bit. Collective.
void Simulation::check_copies() const {
  struct Copy {
    ParticleId id;
    std::int64_t holder;
    double x_rebuild[3], allow;
  };
  const auto less = [](const Copy& a, const Copy& b) {
    return a.id != b.id ? a.id < b.id : a.holder < b.holder;
  };
  const CellGrid& grid = dec_.grid();
  std::vector<Copy> expected, held;
  std::string wrong_owner;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    Copy c{p_.id[i],
           comm_.rank(),
           {p_.x_rebuild[i][0], p_.x_rebuild[i][1], p_.x_rebuild[i][2]},
           allow_[i]};
    if (i >= p_.n_owned) {
      held.push_back(c);
      continue;
    }
    const auto cell = grid.coords(p_.x_rebuild[i]);
    if (wrong_owner.empty() && dec_.owner(grid.index(cell)) != comm_.rank())
      wrong_owner = "particle " + std::to_string(p_.id[i]) + " is owned by rank " +
                    std::to_string(comm_.rank()) + ", not by its reference cell's owner";
    for (int r : ranks_around(cell)) {
      c.holder = r;
      expected.push_back(c);
    }
  }
  std::vector<Copy> all_expected = comm_.all_gather_v(expected),
                    all_held = comm_.all_gather_v(held);
  std::sort(all_expected.begin(), all_expected.end(), less);
  std::sort(all_held.begin(), all_held.end(), less);
  std::string msg = wrong_owner;
  const std::size_t n = std::min(all_expected.size(), all_held.size());
  for (std::size_t k = 0; k < n && msg.empty(); ++k) {
    const Copy &e = all_expected[k], &h = all_held[k];
    if (e.id != h.id || e.holder != h.holder) {
      const ParticleId id = less(e, h) ? e.id : h.id;
      std::string want, have;
      for (const Copy& c : all_expected)
        if (c.id == id) want += " " + std::to_string(c.holder);
      for (const Copy& c : all_held)
        if (c.id == id) have += " " + std::to_string(c.holder);
      msg = "particle " + std::to_string(id) + " has copies on ranks {" + have +
            " }, where a rebuild would put them on {" + want + " }";
    } else if (std::memcmp(e.x_rebuild, h.x_rebuild, sizeof e.x_rebuild) != 0 ||
               std::memcmp(&e.allow, &h.allow, sizeof e.allow) != 0)
      msg = "particle " + std::to_string(e.id) + ": its copy on rank " + std::to_string(h.holder) +
            " has another reference position or allowance";
  }
  if (msg.empty() && all_expected.size() != all_held.size())
    msg = std::to_string(all_held.size()) + " copies held where a rebuild would make " +
          std::to_string(all_expected.size());
  const Comm::Failure f = comm_.first_failure(msg.empty() ? 0 : 1, msg);
  if (f.code != 0)
    throw std::logic_error("after the re-listing at step " + std::to_string(step_) + ": " +
                           f.message);
}

// The slots change sides (handover.hpp): the particles that left here become ghosts, those
// handed here become owned, the copies no longer needed go, the lists and the halo plan follow.
// Returns the old index of each wall candidate of the reordered wall list, if the slots moved.
std::optional<std::vector<std::int32_t>>
Simulation::hand_over(const std::vector<std::int32_t>& leaving,
                      const std::vector<Halo::Handover>& handovers, const Halo::RelistIn& got,
                      std::vector<std::uint8_t>& is_mover) {
  const SlotOrder order = handover_order(p_, leaving, got.arrivals, got.dropped);
  std::optional<std::vector<std::int32_t>> wall_of_reordered;
  if (!order.identity()) { // (a rank that only learned of new owners elsewhere moves nothing)
    // A particle that left is a copy now: no force pass here writes its force and torque.
    for (std::int32_t s : leaving) {
      const auto i = static_cast<std::size_t>(s);
      p_.f[i] = Vec3::Zero();
      p_.torque[i] = Vec3::Zero();
    }
    reorder_particles(order, p_);
    reorder_by_slot(order, allow_);
    reorder_by_slot(order, is_mover);
    renumber_pairs(order, pairs_);
    reorder_gather_rows(order, gather_);
    wall_of_reordered = reorder_wall_rows(order, walls_);
  }
  std::vector<std::pair<std::int32_t, int>> now_ghost;
  for (const Halo::Handover& h : handovers)
    now_ghost.emplace_back(order.new_of_old[static_cast<std::size_t>(h.slot)], h.to);
  for (const auto& [slot, owner] : got.new_owner)
    now_ghost.emplace_back(order.new_of_old[static_cast<std::size_t>(slot)], owner);
  std::vector<std::pair<std::int32_t, std::vector<int>>> now_owned;
  for (std::int32_t g : got.arrivals) { // sent to the ranks around its (new) reference cell
    const std::int32_t k = order.new_of_old[static_cast<std::size_t>(g)];
    now_owned.emplace_back(
        k, ranks_around(dec_.grid().coords(p_.x_rebuild[static_cast<std::size_t>(k)])));
  }
  halo_.reassign(order, p_, now_ghost, now_owned);
  return wall_of_reordered;
}

void Simulation::set_cell_owners(std::vector<int> owner) {
  dec_ = Decomposition(dec_.grid(), std::move(owner), comm_.size(), dec_.version() + 1);
  rebuild_pending_ = true; // the halo sees the new version at the rebuild and replans
}

// At the start of a step, where the lists hold the last force pass (a rebuild here is like any
// other: history is stashed from the touching contacts and attached to the new lists).
void Simulation::balance() {
  BalanceSample sample;
  RebalanceEvent event;
  std::optional<std::vector<int>> owner;
  {
    ScopedPhase t(timers_, Phase::Balance);
    sample = balancer_.measure(comm_, dec_, p_, step_);
    double step_clock = 0; // seconds of stepping so far: every phase but output and balancing
    for (int k = 0; k < static_cast<int>(Phase::Count); ++k)
      if (k != static_cast<int>(Phase::Output) && k != static_cast<int>(Phase::Balance))
        step_clock += timers_.seconds(static_cast<Phase>(k));
    owner = balancer_.propose(comm_, dec_, p_, sample, step_clock, event);
  }
  last_sample_ = sample;
  ++balance_checks_;
  if (event.step < 0) return; // nothing was tried
  if (owner) {
    const auto t0 = std::chrono::steady_clock::now();
    set_cell_owners(std::move(*owner));
    rebuild(); // timed in its own phases (migrate, ghost build, lists)
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    event.particles_migrated = comm_.sum(static_cast<std::int64_t>(migrated_));
    event.seconds_migrate = comm_.max(s);
    balancer_.note_cost(comm_.max(event.seconds_graph + event.seconds_partition) +
                        event.seconds_migrate);
  }
  rebalance_events_.push_back(event);
}

// Walls first (they are few), then the pairs (pair_pass, force_pass.hpp).
void Simulation::compute_forces() {
  ForceStats fs;
  const double dt = scene_.time.dt;
  const bool arm_full_overlap = wall_arm_is_full_overlap(scene_.contact);
  std::visit(
      [&](const auto& law) {
        {
          ScopedPhase t(timers_, Phase::WallForces);
          compute_wall_forces(law, materials_, p_, scene_.walls, arm_full_overlap, walls_, store_,
                              dt, fs);
        }
        pair_pass(law, materials_, p_, pairs_, gather_, walls_, store_, touch_, scene_.gravity, dt,
                  kernel_, fs, [&](PairPassPart part, const auto& f) {
                    ScopedPhase t(timers_,
                                  part == PairPassPart::Gather ? Phase::Gather : Phase::PairForces);
                    f();
                  });
      },
      law_);
  max_overlap_ratio_ = fs.max_overlap_ratio;
  pair_contacts_ = fs.pair_contacts;
  wall_contacts_ = fs.wall_contacts;
}

// The forces of the initial state F(x0, v0), for the first half-kick: a rebuild at x0 and one
// force pass with the real dt (the rolling cap needs it). The tangential history that pass
// wrote (u_t dt from v0) is zeroed again, so the first real step starts every contact from zero
// history exactly as it would without this pass; only f, torque and the contact counts (the
// rolling cap's N_roll) remain. The store stays consistent with the lists of this pass.
void Simulation::prime_forces() {
  if (primed_) return;
  primed_ = true;
  if (list_update_due() != ListUpdate::None) rebuild();
  compute_forces();
  if (const int w = store_.width(); w > 0) {
    for (std::int32_t k : touch_.pair)
      std::fill_n(store_.pair_history_of(static_cast<std::size_t>(k)), w, 0.0);
    for (std::size_t t = 0; t < walls_.touching.size(); ++t)
      std::fill_n(store_.wall_history(t), w, 0.0);
  }
}

// The ghosts' moving fields for this step. The force pass reads only the copies in a candidate
// pair, so the refresh ships only those (Halo::select), except before what reads every copy: a
// re-listing of the movers (the other ranks' movers take new reference positions and
// allowances from their copies here) and the next step's feed event (its particles are listed
// against every copy's position). The decision is the same on every rank: the list update is
// global, the feed schedule and the lists' changes are the same everywhere.
void Simulation::refresh_ghosts(ListUpdate update) {
  if (halo_.neighbor_ranks().empty()) return; // one rank, or no neighbour: no copies
  if (!listed_refresh_ || update == ListUpdate::Movers || feed_.event_due(step_ + 1)) {
    halo_.refresh(comm_, p_);
    return;
  }
  if (reselect_ghosts_) {
    halo_.select(comm_, p_, listed_ghosts());
    reselect_ghosts_ = false;
  }
  halo_.refresh_listed(comm_, p_);
}

// Which slots a candidate pair reads (owned ones too; the halo looks at the ghosts only).
std::vector<std::uint8_t> Simulation::listed_ghosts() const {
  std::vector<std::uint8_t> listed(p_.size(), 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    listed[static_cast<std::size_t>(pairs_.a[k])] = 1;
    listed[static_cast<std::size_t>(pairs_.b[k])] = 1;
  }
  return listed;
}

// One velocity-Verlet step. Forces are evaluated at the new positions with the half-step
// velocities (ARCHITECTURE.md explains why).
void Simulation::step() {
  if (!primed_) prime_forces(); // once, before the first kick
  if (balancer_.due(step_)) balance();
  if (feed_.event_due(step_)) {
    ScopedPhase t(timers_, Phase::Feed);
    feed_event();
  }
  {
    ScopedPhase t(timers_, Phase::Integrate);
    kick_drift();
  }
  ListUpdate update = ListUpdate::None;
  {
    ScopedPhase t(timers_, Phase::Neighbor);
    update = list_update_due();
  }
  if (update == ListUpdate::Full) {
    rebuild(); // brings fresh ghosts
  } else {
    {
      ScopedPhase t(timers_, Phase::Halo);
      refresh_ghosts(update);
    }
    if (update == ListUpdate::Movers) relist_movers(); // needs the ghosts' new positions
  }
  compute_forces();
  {
    ScopedPhase t(timers_, Phase::Integrate);
    kick();
  }
  ++step_;
}

void Simulation::run_steps(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) step();
}

GlobalStats Simulation::stats() const {
  GlobalStats g;
  g.particles = comm_.sum(static_cast<std::int64_t>(p_.n_owned));
  // Per species, summed independently of the rank count (the snapshots record them).
  std::vector<std::vector<double>> ke(static_cast<std::size_t>(materials_.n_species()));
  double vmax = 0;
  for (std::size_t i = 0; i < p_.n_owned; ++i) {
    ke[static_cast<std::size_t>(p_.species[i])].push_back(
        0.5 * p_.mass[i] * p_.v[i].squaredNorm() + 0.5 * p_.inertia[i] * p_.omega[i].squaredNorm());
    vmax = std::max(vmax, p_.v[i].norm());
  }
  g.kinetic_energy = comm_.reproducible_sums(ke);
  g.pair_contacts = comm_.sum(pair_contacts_);
  g.wall_contacts = comm_.sum(wall_contacts_);
  g.max_overlap_ratio = comm_.max(max_overlap_ratio_);
  g.max_speed = comm_.max(vmax);
  g.local_max = comm_.max(static_cast<std::int64_t>(p_.n_owned));
  g.local_min = -comm_.max(-static_cast<std::int64_t>(p_.n_owned));
  g.imbalance = balancer_.measure(comm_, dec_, p_, step_).imbalance;
  return g;
}

std::vector<HistoryRecord> Simulation::history() const {
  return store_.records(p_, pairs_, gather_, walls_);
}

void Simulation::restore(std::int64_t step, ParticleId next_id, std::int64_t expected,
                         const FeedState& feed, const Particles& all,
                         const std::vector<HistoryRecord>& records) {
  const CellGrid& grid = dec_.grid();
  p_ = Particles();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto c = grid.coords(all.x[i]);
    if (!grid.inside(c) || dec_.owner(grid.index(c)) != comm_.rank()) continue;
    p_.push_back(all.id[i], all.species[i], all.radius[i], all.mass[i], all.x[i], all.v[i],
                 all.omega[i]);
    p_.inertia.back() = all.inertia[i];
    p_.f.back() = all.f[i];
    p_.torque.back() = all.torque[i];
    p_.contacts.back() = all.contacts[i];
  }
  p_.n_owned = p_.size();
  clear_lists();
  store_.stash_records(p_, records);
  step_ = step;
  balancer_.restart_at(step); // the gain's horizon counts from the resume, not from step 0
  next_id_ = next_id;
  expected_ = expected;
  feed_.state() = feed;
  rebuild_pending_ = true;
  primed_ = step > 0; // a later checkpoint carries the forces of its state
}

std::size_t Simulation::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = p_.bytes();
  b += bytes(pairs_.a) + bytes(pairs_.b) + bytes(pairs_.type);
  b += bytes(touch_.pair) + bytes(touch_.slot) + bytes(touch_.result);
  b += bytes(walls_.particle) + bytes(walls_.wall) + bytes(walls_.element) + bytes(walls_.offset) +
       bytes(walls_.touching) + bytes(walls_.slot) + bytes(walls_.normal) + bytes(walls_.overlap) +
       bytes(walls_.force) + bytes(walls_.torque);
  b += bytes(gather_.offset) + bytes(gather_.entry);
  return b + store_.bytes();
}

void select_pair_kernel(Simulation& sim, const std::string& choice, bool log) {
  if (choice == "scalar") {
    sim.set_pair_kernel(PairKernel::Scalar);
  } else if (choice == "simd") {
    std::string note;
    if (choose_pair_kernel(true, note) != PairKernel::Simd4)
      throw std::invalid_argument("--pair-kernel simd: " + note);
    sim.set_pair_kernel(PairKernel::Simd4);
  } else if (choice != "auto") {
    throw std::invalid_argument("--pair-kernel " + choice + ": expected auto, simd or scalar");
  }
  if (!log) return;
  std::printf("pair pass: %s", pair_kernel_name(sim.pair_kernel()));
  if (choice == "auto" && !sim.pair_kernel_note().empty())
    std::printf(" (%s)", sim.pair_kernel_note().c_str());
  std::printf("\n");
}

} // namespace segdem
