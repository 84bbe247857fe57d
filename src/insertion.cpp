#include "segdem/insertion.hpp"

#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace segdem {

namespace {

constexpr std::uint64_t kFeedStream = 1;
constexpr std::uint64_t kPackStream = 2;

bool clear_of_walls(const std::vector<WallSpec>& walls, const Vec3& x, double r) {
  for (const WallSpec& w : walls) {
    if (wall_clearance(w.shape, x) < r) return false;
  }
  return true;
}

bool overlaps(const Vec3& x, double r, const Obstacle& o) {
  const double s = r + o.r;
  return (x - o.x).squaredNorm() < s * s;
}

// A hash grid over placed spheres for the pack, where thousands of spheres are placed.
class SphereGrid {
public:
  explicit SphereGrid(double cell) : cell_(cell) {}
  void add(const Obstacle& o) { cells_[key(o.x)].push_back(o); }
  bool overlaps_any(const Vec3& x, double r) const {
    const long cx = coord(x.x()), cy = coord(x.y()), cz = coord(x.z());
    for (long i = cx - 1; i <= cx + 1; ++i)
      for (long j = cy - 1; j <= cy + 1; ++j)
        for (long k = cz - 1; k <= cz + 1; ++k) {
          auto it = cells_.find(pack(i, j, k));
          if (it == cells_.end()) continue;
          for (const Obstacle& o : it->second)
            if (overlaps(x, r, o)) return true;
        }
    return false;
  }

private:
  long coord(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  static std::uint64_t pack(long i, long j, long k) {
    return (static_cast<std::uint64_t>(i & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(j & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(k & 0x1FFFFF);
  }
  std::uint64_t key(const Vec3& x) const { return pack(coord(x.x()), coord(x.y()), coord(x.z())); }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<Obstacle>> cells_;
};

} // namespace

int next_species(const std::vector<double>& fed_volume, const std::vector<double>& fractions,
                 const std::vector<double>& particle_volume) {
  double total = 0;
  for (double v : fed_volume) total += v;
  int best = 0;
  double best_deficit = -1e300;
  for (std::size_t k = 0; k < fractions.size(); ++k) {
    if (fractions[k] <= 0) continue;
    // How far below its share this species would still be after adding one of its particles,
    // measured in its own particles.
    const double deficit =
        (fractions[k] * (total + particle_volume[k]) - fed_volume[k]) / particle_volume[k];
    if (deficit > best_deficit) {
      best_deficit = deficit;
      best = static_cast<int>(k);
    }
  }
  return best;
}

Feed::Feed(const Scene& scene, const MaterialTable& materials)
    : spec_(scene.feed), dt_(scene.time.dt), walls_(scene.walls) {
  for (int k = 0; k < materials.n_species(); ++k) {
    const SpeciesConstants& s = materials.species(k);
    fractions_.push_back(scene.species[k].feed_fraction);
    volume_.push_back(4.0 / 3.0 * kPi * s.radius * s.radius * s.radius);
    mass_.push_back(s.mass);
    radius_.push_back(s.radius);
  }
  state_.fed_volume.assign(fractions_.size(), 0.0);
  blocked_.assign(scene.species.size(), 0);
  rng_.seed = scene.seed;
  rng_.stream = kFeedStream;
}

bool Feed::event_due(std::int64_t step) const {
  if (!spec_.enabled || finished()) return false;
  const double t = static_cast<double>(step) * dt_;
  const double next = spec_.start_time + static_cast<double>(state_.events) * spec_.interval;
  return t >= next;
}

bool Feed::finished() const {
  if (spec_.target_count > 0 && state_.inserted >= spec_.target_count) return true;
  if (spec_.target_mass > 0 && state_.inserted_mass >= spec_.target_mass) return true;
  return false;
}

double Feed::owed_mass() const {
  if (!spec_.enabled || state_.events == 0 || finished()) return 0;
  double due = spec_.mass_rate * static_cast<double>(state_.events) * spec_.interval;
  if (spec_.target_mass > 0) due = std::min(due, spec_.target_mass);
  return std::max(0.0, due - state_.inserted_mass);
}

void Feed::region_box(Vec3& lo, Vec3& hi) const {
  // Centre placement puts centres up to the inlet's edge, so spheres reach a radius past it.
  const double reach = spec_.placement == FeedPlacement::Center
                           ? *std::max_element(radius_.begin(), radius_.end())
                           : 0.0;
  const double hx =
      (spec_.shape == InletShape::Circle ? 0.5 * spec_.diameter : 0.5 * spec_.length) + reach;
  const double hy =
      (spec_.shape == InletShape::Circle ? 0.5 * spec_.diameter : 0.5 * spec_.width) + reach;
  lo = spec_.center - Vec3(hx, hy, 0);
  hi = spec_.center + Vec3(hx, hy, spec_.region_height);
}

bool Feed::try_place(int species, std::int64_t attempt, const std::vector<Obstacle>& obstacles,
                     const std::vector<NewParticle>& placed, Vec3& x) const {
  const double r = radius_[species];
  const auto ev = static_cast<std::uint64_t>(state_.events);
  const auto at = static_cast<std::uint64_t>(attempt);
  const double u0 = rng_.uniform(ev, at, 0), u1 = rng_.uniform(ev, at, 1),
               u2 = rng_.uniform(ev, at, 2);
  Vec3 offset;
  if (spec_.shape == InletShape::Circle) {
    const double margin = spec_.placement == FeedPlacement::WholeSphere ? r : 0.0;
    const double reach = std::max(0.0, 0.5 * spec_.diameter - margin);
    const double rho = reach * std::sqrt(u0), phi = 2.0 * kPi * u1;
    offset = Vec3(rho * std::cos(phi), rho * std::sin(phi), 0);
  } else {
    const double margin = spec_.placement == FeedPlacement::WholeSphere ? 2 * r : 0.0;
    offset = Vec3((u0 - 0.5) * std::max(0.0, spec_.length - margin),
                  (u1 - 0.5) * std::max(0.0, spec_.width - margin), 0);
  }
  offset.z() = r + u2 * std::max(0.0, spec_.region_height - 2 * r);
  x = spec_.center + offset;
  if (!clear_of_walls(walls_, x, r)) return false;
  for (const Obstacle& o : obstacles)
    if (overlaps(x, r, o)) return false;
  for (const NewParticle& p : placed)
    if (overlaps(x, r, Obstacle{p.x, radius_[p.species]})) return false;
  return true;
}

std::vector<Feed::Owed> Feed::owed_species(double due) const {
  std::vector<double> fed = state_.fed_volume;
  double mass = state_.inserted_mass;
  std::int64_t count = state_.inserted;
  std::vector<Owed> owed;
  while (mass < due && (spec_.target_count == 0 || count < spec_.target_count)) {
    const int k = next_species(fed, fractions_, volume_);
    owed.push_back(Owed{k, static_cast<std::int64_t>(owed.size())});
    fed[static_cast<std::size_t>(k)] += volume_[static_cast<std::size_t>(k)];
    mass += mass_[static_cast<std::size_t>(k)];
    ++count;
  }
  if (spec_.order == FeedOrder::LargestFirst) // ties (equal radii) keep the drawn order
    std::stable_sort(owed.begin(), owed.end(), [this](const Owed& a, const Owed& b) {
      return radius_[static_cast<std::size_t>(a.species)] >
             radius_[static_cast<std::size_t>(b.species)];
    });
  return owed;
}

std::vector<NewParticle> Feed::run_event(double t, const std::vector<Obstacle>& obstacles,
                                         ParticleId& next_id, FeedEventReport& report) {
  std::vector<NewParticle> placed;
  // An event delivers the mass of the interval it opens, so particles appear at start_time
  // (before 2026-12-24 an event delivered the interval behind it: nothing at start_time).
  double due =
      t >= spec_.start_time ? spec_.mass_rate * (t - spec_.start_time + spec_.interval) : 0;
  if (spec_.target_mass > 0) due = std::min(due, spec_.target_mass);
  std::int64_t attempt = 0;
  report = {};
  // A particle that finds no place ends the event for every particle drawn after it: what is
  // placed is then the drawn sequence up to it (the mix stays tracked) plus, largest first, the
  // larger spheres drawn later. Stopping at the first failure instead would, largest first, feed
  // only large spheres into a crowded column. Interleaved, this is the first failure.
  std::int64_t cutoff = std::numeric_limits<std::int64_t>::max();
  std::vector<bool> blocked_now(blocked_.size(), false);
  for (const Owed& o : owed_species(due)) {
    if (o.drawn >= cutoff) continue;
    const int k = o.species;
    ++report.requested;
    bool ok = false;
    Vec3 x;
    for (int a = 0; a < spec_.max_attempts && !ok; ++a)
      ok = try_place(k, attempt++, obstacles, placed, x);
    if (!ok) { // the region is full for now; the rest is owed to the next event
      if (!blocked_now[static_cast<std::size_t>(k)]) ++blocked_[static_cast<std::size_t>(k)];
      blocked_now[static_cast<std::size_t>(k)] = true;
      cutoff = o.drawn;
      continue;
    }
    placed.push_back(NewParticle{next_id++, k, x, spec_.velocity});
    state_.fed_volume[static_cast<std::size_t>(k)] += volume_[static_cast<std::size_t>(k)];
    state_.inserted_mass += mass_[static_cast<std::size_t>(k)];
    ++state_.inserted;
  }
  // requested counts the particles tried: the placed ones and those that found no place.
  report.inserted = static_cast<std::int64_t>(placed.size());
  state_.requested += report.requested;
  const bool short_event = report.inserted < report.requested;
  if (short_event) {
    ++state_.shortfall_events;
    ++state_.consecutive_short;
  } else {
    state_.consecutive_short = 0;
  }
  ++state_.events;
  return placed;
}

std::vector<NewParticle> pack_particles(const Scene& scene, const MaterialTable& materials,
                                        const std::vector<Obstacle>& existing,
                                        ParticleId& next_id) {
  const PackSpec& spec = scene.pack;
  std::vector<double> fractions, volume;
  double r_max = 0;
  for (int k = 0; k < materials.n_species(); ++k) {
    const double r = materials.species(k).radius;
    fractions.push_back(scene.species[k].feed_fraction);
    volume.push_back(4.0 / 3.0 * kPi * r * r * r);
    r_max = std::max(r_max, r);
  }
  SphereGrid grid(2.0 * r_max);
  for (const Obstacle& o : existing) grid.add(o);
  CounterRng rng{scene.seed, kPackStream};
  std::vector<double> fed(fractions.size(), 0.0);
  std::vector<NewParticle> placed;
  const Vec3 span = spec.hi - spec.lo;
  for (std::int64_t n = 0; n < spec.count; ++n) {
    const int k = next_species(fed, fractions, volume);
    const double r = materials.species(k).radius;
    bool ok = false;
    Vec3 x;
    for (int a = 0; a < spec.max_attempts && !ok; ++a) {
      const auto ev = static_cast<std::uint64_t>(n), at = static_cast<std::uint64_t>(a);
      x = spec.lo + Vec3(rng.uniform(ev, at, 0) * span.x(), rng.uniform(ev, at, 1) * span.y(),
                         rng.uniform(ev, at, 2) * span.z());
      ok = clear_of_walls(scene.walls, x, r) && !grid.overlaps_any(x, r);
    }
    if (!ok) break; // full: the caller reports the shortfall
    grid.add(Obstacle{x, r});
    fed[k] += volume[k];
    placed.push_back(NewParticle{next_id++, k, x, spec.velocity});
  }
  return placed;
}

} // namespace segdem
