#include "segdem/app/impact_probe.hpp"

#include "segdem/materials.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace segdem {

namespace {

constexpr double kMaxProbeSteps = 2e6; // a probe that would run longer is refused, never run

double largest_diameter(const Scene& s) {
  double d = 0;
  for (const SpeciesSpec& sp : s.species) d = std::max(d, sp.diameter);
  return d;
}

double smallest_diameter(const Scene& s) {
  double d = s.species.front().diameter;
  for (const SpeciesSpec& sp : s.species) d = std::min(d, sp.diameter);
  return d;
}

// The deck's species and law in an empty box with no gravity; a few wide cells keep it cheap.
Scene probe_scene(const Scene& deck, double dt) {
  Scene s;
  s.name = "impact-probe";
  s.seed = 1;
  s.species = deck.species;
  s.contact = deck.contact;
  const double half = 20.0 * largest_diameter(deck);
  s.domain_lo = Vec3(-half, -half, -half);
  s.domain_hi = Vec3(half, half, half);
  s.gravity = Vec3::Zero();
  s.time.dt = dt;
  s.time.duration = 1.0; // unused: the probe steps itself
  s.neighbor.skin = 0.25 * smallest_diameter(deck);
  s.neighbor.cell_size = half / 2.0;
  s.output.progress_interval = 1e9;
  s.output.final_state = false;
  return s;
}

double kinetic_energy(const Particles& p) {
  double e = 0;
  for (std::size_t k = 0; k < p.n_owned; ++k)
    e += 0.5 * p.mass[k] * p.v[k].squaredNorm() + 0.5 * p.inertia[k] * p.omega[k].squaredNorm();
  return e;
}

double parabola_peak(double before, double peak, double after) {
  const double curvature = before - 2.0 * peak + after;
  if (curvature >= 0) return peak;
  const double s = 0.5 * (before - after) / curvature;
  return peak - 0.25 * (before - after) * s;
}

} // namespace

ImpactMeasure measure_impact(const Scene& scene, const ImpactSetup& in) {
  const int n = static_cast<int>(scene.species.size());
  if (in.a < 0 || in.a >= n || in.b < kImpactWall || in.b >= n)
    throw std::invalid_argument("impact probe: species index out of range");
  if (!(in.dt > 0) || !(in.speed > 0) || !(in.angle >= 0 && in.angle < 1.5) ||
      !(in.phase >= 0 && in.phase < 1))
    throw std::invalid_argument("impact probe: expected dt > 0, speed > 0, 0 <= angle < 1.5 rad "
                                "and 0 <= phase < 1");
  Scene s = probe_scene(scene, in.dt);
  const MaterialTable mat(s);
  const bool wall = in.b == kImpactWall;
  const PairConstants& c = wall ? mat.wall(in.a) : mat.pair(in.a, in.b);
  const double ra = 0.5 * s.species[static_cast<std::size_t>(in.a)].diameter;
  const double rb = wall ? 0.0 : 0.5 * s.species[static_cast<std::size_t>(in.b)].diameter;
  // Particle a falls along -z onto b (at rest at the origin) or onto the plane z = 0; the first
  // contact comes `phase` of a step after the end of step 3, with a straight above b then (it
  // starts gap tan(angle) upstream), so the impact is at `angle` for every dt and phase.
  const double gap = (3.0 + in.phase) * in.speed * in.dt;
  ParticleSpec pa;
  pa.species = in.a;
  pa.position = Vec3(-gap * std::tan(in.angle), 0, ra + rb + gap);
  pa.velocity = Vec3(in.speed * std::tan(in.angle), 0, -in.speed);
  s.particles.push_back(pa);
  if (wall) {
    PlaneWall floor;
    s.walls.push_back(WallSpec{"floor", floor});
  } else {
    ParticleSpec pb;
    pb.species = in.b;
    s.particles.push_back(pb);
  }

  Simulation sim(s, Comm(MPI_COMM_SELF));
  const auto find = [](const Particles& p, ParticleId id) {
    for (std::size_t k = 0; k < p.n_owned; ++k)
      if (p.id[k] == id) return k;
    throw std::runtime_error("impact probe: a particle left the probe's box (a non-finite or "
                             "runaway impact)");
  };
  const auto overlap = [&](const Particles& p) {
    const Vec3 xa = p.x[find(p, 0)];
    return wall ? ra - xa.z() : ra + rb - (xa - p.x[find(p, 1)]).norm();
  };
  const double e0 = kinetic_energy(sim.particles());
  // Damped and sticking contacts last longer than the undamped Hertz time: a generous budget.
  const double t_budget = 20.0 * MaterialTable::hertz_contact_time(c, in.speed) + 10.0 * in.dt;
  const double budget_steps = t_budget / in.dt;
  if (!(budget_steps <= kMaxProbeSteps)) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "impact probe: the impact would take %.3g steps of dt = %.3g s (at most %.0f "
                  "are run)",
                  budget_steps, in.dt, kMaxProbeSteps);
    throw std::runtime_error(why);
  }
  const auto max_steps = static_cast<long>(budget_steps) + 10;

  ImpactMeasure m;
  double prev = overlap(sim.particles());
  double t_start = -1, before = prev, peak = prev, after = 0;
  bool rising = true;
  for (long k = 0; k < max_steps; ++k) {
    sim.step();
    const double d = overlap(sim.particles());
    const double t = sim.time();
    if (t_start < 0 && d > 0) t_start = t - in.dt * d / (d - prev);
    if (t_start >= 0 && d > 0) {
      ++m.steps;
      if (rising && d < prev && m.steps > 1) { // the first sample past the peak
        after = d;
        rising = false;
      } else if (rising) {
        before = peak;
        peak = d;
      }
    }
    if (t_start >= 0 && d <= 0) {
      m.contact_time = t - in.dt * d / (d - prev) - t_start;
      m.separated = true;
      break;
    }
    prev = d;
  }
  m.peak_overlap = rising ? peak : parabola_peak(before, peak, after);
  const Particles& p = sim.particles();
  const std::size_t ia = find(p, 0);
  const Vec3 normal = wall ? Vec3::UnitZ() : Vec3((p.x[ia] - p.x[find(p, 1)]).normalized());
  const Vec3 v_rel = wall ? p.v[ia] : Vec3(p.v[ia] - p.v[find(p, 1)]);
  m.restitution = v_rel.dot(normal) / in.speed;
  m.energy_loss = 1.0 - kinetic_energy(p) / e0;
  if (!std::isfinite(m.restitution) || !std::isfinite(m.energy_loss) ||
      !std::isfinite(m.peak_overlap))
    throw std::runtime_error("impact probe: the impact of species " + std::to_string(in.a) +
                             " gave a non-finite state (restitution " +
                             std::to_string(m.restitution) + ")");
  return m;
}

std::vector<ContactError> contact_errors(const Scene& scene, double dt, const ErrorOptions& o) {
  const MaterialTable mat(scene);
  const double dt_ref = o.converged_fraction * mat.min_rayleigh_time();
  std::vector<std::pair<int, int>> types;
  const int n = static_cast<int>(scene.species.size());
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) types.emplace_back(a, b);
  if (!scene.walls.empty()) // no wall, no wall contact
    for (int a = 0; a < n; ++a) types.emplace_back(a, kImpactWall);

  std::vector<ContactError> out;
  for (const auto& [a, b] : types) {
    ContactError r;
    r.a = a;
    r.b = b;
    r.label =
        scene.species[static_cast<std::size_t>(a)].name + "-" +
        (b == kImpactWall ? std::string("wall") : scene.species[static_cast<std::size_t>(b)].name);
    ImpactSetup head{a, b, o.speed, 0.0, dt_ref, 0.0};
    ImpactSetup oblique = head;
    oblique.angle = o.oblique_angle;
    const ImpactMeasure ref = measure_impact(scene, head);
    const ImpactMeasure ref_oblique = measure_impact(scene, oblique);
    r.restitution = ref.restitution;
    r.contact_time = ref.contact_time;
    r.peak_overlap = ref.peak_overlap;
    r.energy_loss = ref_oblique.energy_loss;
    r.separated = ref.separated && ref_oblique.separated;
    r.steps_per_contact = ref.contact_time / dt;
    // At or below the converged step the errors are those of the reference itself.
    r.finer_than_reference = dt <= dt_ref;
    for (int k = 0; k < o.phases && !r.finer_than_reference; ++k) {
      head.dt = oblique.dt = dt;
      head.phase = oblique.phase = static_cast<double>(k) / o.phases;
      const ImpactMeasure h = measure_impact(scene, head);
      const ImpactMeasure q = measure_impact(scene, oblique);
      r.separated = r.separated && h.separated && q.separated;
      if (!r.separated) break;
      const double errs[4] = {
          h.restitution - ref.restitution, h.contact_time / ref.contact_time - 1.0,
          h.peak_overlap / ref.peak_overlap - 1.0, q.energy_loss - ref_oblique.energy_loss};
      double* mean[4] = {&r.e_mean, &r.tc_mean, &r.overlap_mean, &r.loss_mean};
      double* worst[4] = {&r.e_worst, &r.tc_worst, &r.overlap_worst, &r.loss_worst};
      for (int j = 0; j < 4; ++j) {
        *mean[j] += errs[j] / o.phases;
        if (std::abs(errs[j]) > std::abs(*worst[j])) *worst[j] = errs[j];
      }
    }
    if (!r.separated) { // a contact that never ends has no rebound, duration or error to give
      const double none = std::numeric_limits<double>::quiet_NaN();
      r.restitution = r.contact_time = r.peak_overlap = r.energy_loss = none;
      r.steps_per_contact = none;
      r.e_mean = r.e_worst = r.tc_mean = r.tc_worst = none;
      r.overlap_mean = r.overlap_worst = r.loss_mean = r.loss_worst = none;
    }
    out.push_back(r);
  }
  return out;
}

} // namespace segdem
