// Head-on Hertz impacts without damping or friction (physics.md 3(a)): peak overlap, peak force
// and contact time against the table, energy conservation through the contact, exact momentum
// for the unequal pair, and symmetry under relabelling and mirroring.
//
// Step: dt = t_c / 100 of the case being run (physics.md 3: dt <= t_c/50). The contact time is
// taken from the interpolated zero crossings of the overlap (free flight on both sides is linear
// in t), so the step does not quantise it; t_c/100 keeps the velocity-Verlet energy error of the
// contact (~(omega dt)^2/8) at 1.5e-4. Every impact is run at four contact phases.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <iterator>
#include <string>
#include <vector>

using namespace segdem;

namespace {

constexpr int kWall = -1;

// One row of the physics.md 3(a) table.
struct ImpactCase {
  const char* name;
  int a, b; // species (0 small, 1 large); b = kWall for the floor
  double v; // relative normal speed, m/s
  double delta_max, f_max, t_c;
};

const ImpactCase kTable[] = {
    {"SS_0p5", 0, 0, 0.5, 26.44e-6, 0.0223, 1.557e-4},
    {"SS_1", 0, 0, 1.0, 46.04e-6, 0.0512, 1.355e-4},
    {"SS_2", 0, 0, 2.0, 80.16e-6, 0.1176, 1.180e-4},
    {"LL_0p5", 1, 1, 0.5, 66.11e-6, 0.139, 3.892e-4},
    {"LL_1", 1, 1, 1.0, 115.10e-6, 0.320, 3.388e-4},
    {"LL_2", 1, 1, 2.0, 200.40e-6, 0.735, 2.949e-4},
    {"LS_0p5", 1, 0, 0.5, 31.69e-6, 0.0349, 1.866e-4},
    {"LS_1", 1, 0, 1.0, 55.18e-6, 0.0803, 1.624e-4},
    {"LS_2", 1, 0, 2.0, 96.08e-6, 0.1844, 1.414e-4},
    {"SWall_0p5", 0, kWall, 0.5, 30.38e-6, 0.0388, 1.788e-4},
    {"SWall_1", 0, kWall, 1.0, 52.89e-6, 0.0891, 1.557e-4},
    {"SWall_2", 0, kWall, 2.0, 92.08e-6, 0.2047, 1.355e-4},
    {"LWall_0p5", 1, kWall, 0.5, 75.94e-6, 0.242, 4.470e-4},
    {"LWall_1", 1, kWall, 1.0, 132.22e-6, 0.557, 3.892e-4},
    {"LWall_2", 1, kWall, 2.0, 230.20e-6, 1.279, 3.388e-4},
};

struct ImpactResult {
  double delta_max = 0, f_max = 0, t_c = 0;
  double e = 0;                            // rebound / approach relative normal speed
  double energy_error = 0;                 // max |E_kin + U_n - E_0| / E_0 over the run
  double momentum_step_error = 0;          // max |P_k - P_k-1| / sum |m v_0| over the run (pairs)
  double momentum_drift = 0;               // max |P_k - P_0| / sum |m v_0| (round-off random walk)
  bool third_law_exact = true;             // f on a == -f on b, bitwise, at every step (pairs)
  Vec3 v_final[2], w_final[2], x_final[2]; // by physical particle (0 = species a's particle)
};

// Options of one run: `swap` lists the two particles in the opposite order in scene.particles;
// `mirror` reflects the whole set-up through the plane x = 0.
// `phase`: the bodies start (3 + phase) v dt apart, so first contact falls `phase` of a step after
// the end of step 3 (0: the first contact step lands exactly when they touch).
struct RunOptions {
  double dt = 0;
  bool swap = false;
  bool mirror = false;
  double phase = 0;
};

Scene undamped_scene(double dt) {
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
  s.contact.normal = NormalModel::Hertz;
  s.contact.tangential = TangentialModel::Off;
  s.contact.rolling = RollingModel::Off;
  return s;
}

ImpactResult run_impact(const ImpactCase& c, const RunOptions& o) {
  const double dt = o.dt;
  Scene s = undamped_scene(dt);
  const double ra = phys::radius(c.a);
  const double gap = (3.0 + o.phase) * c.v * dt; // contact starts within the first few steps
  const double rs = phys::r_star(c.a, c.b);
  const bool wall = c.b == kWall;
  const double sign = o.mirror ? -1.0 : 1.0;
  // Physical particle 0 (species a) comes from -x (or from above the floor); particle 1 from +x.
  std::vector<ParticleSpec> parts;
  if (wall) {
    s.walls = {scenes::floor_wall(0.0)};
    parts.push_back(scenes::particle(c.a, Vec3(0, 0, ra + gap), Vec3(0, 0, -c.v)));
  } else {
    const double rb = phys::radius(c.b);
    parts.push_back(
        scenes::particle(c.a, Vec3(sign * -(ra + 0.5 * gap), 0, 0), Vec3(sign * 0.5 * c.v, 0, 0)));
    parts.push_back(
        scenes::particle(c.b, Vec3(sign * (rb + 0.5 * gap), 0, 0), Vec3(sign * -0.5 * c.v, 0, 0)));
    if (o.swap) std::swap(parts[0], parts[1]);
  }
  s.particles = parts;
  // id k belongs to scene.particles[k]; map physical particle -> id.
  const ParticleId id_of[2] = {o.swap ? 1 : 0, o.swap ? 0 : 1};

  Simulation sim(s, Comm());
  const double ma = phys::mass(c.a), mb = wall ? 0.0 : phys::mass(c.b);
  auto overlap = [&](const Particles& p) {
    const std::size_t i = phys::find_id(p, id_of[0]);
    if (wall) return ra - p.x[i].z();
    const std::size_t j = phys::find_id(p, id_of[1]);
    return ra + phys::radius(c.b) - (p.x[j] - p.x[i]).norm();
  };
  auto energy = [&](const Particles& p) {
    double e = 0;
    for (std::size_t k = 0; k < p.n_owned; ++k) e += 0.5 * p.mass[k] * p.v[k].squaredNorm();
    const double d = overlap(p);
    if (d > 0) e += phys::hertz_energy(rs, d);
    return e;
  };
  auto momentum = [&](const Particles& p) {
    Vec3 q = Vec3::Zero();
    for (std::size_t k = 0; k < p.n_owned; ++k) q += p.mass[k] * p.v[k];
    return q;
  };
  const double e0 = energy(sim.particles()); // kinetic only: the bodies start apart
  const Vec3 q0 = momentum(sim.particles());
  Vec3 q_prev = q0;
  const double q_scale = wall ? 1.0 : 0.5 * c.v * (ma + mb);

  ImpactResult r;
  double prev = overlap(sim.particles());
  double t_start = -1, t_end = -1;
  const auto max_steps = static_cast<long>(4.0 * c.t_c / dt) + 20;
  long after_end = 0;
  std::vector<double> d_in, f_in; // overlap and |force| during the contact
  for (long k = 0; k < max_steps && after_end < 5; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    const double d = overlap(p);
    const double t = sim.time();
    if (t_start < 0 && d > 0) t_start = t - dt * d / (d - prev);
    if (t_start >= 0 && t_end < 0 && d <= 0) t_end = t - dt * d / (d - prev);
    if (t_end >= 0) ++after_end;
    const std::size_t i = phys::find_id(p, id_of[0]);
    if (t_start >= 0 && t_end < 0) {
      d_in.push_back(d);
      f_in.push_back(p.f[i].norm());
    }
    r.energy_error = std::max(r.energy_error, std::abs(energy(p) - e0) / e0);
    if (!wall) {
      const std::size_t j = phys::find_id(p, id_of[1]);
      const Vec3 q = momentum(p);
      r.momentum_drift = std::max(r.momentum_drift, (q - q0).norm() / q_scale);
      r.momentum_step_error = std::max(r.momentum_step_error, (q - q_prev).norm() / q_scale);
      q_prev = q;
      // Exact negation (== treats +0 and -0 as equal, as the physics does).
      if (!(p.f[i] == Vec3(-p.f[j]))) r.third_law_exact = false;
    }
    prev = d;
  }
  r.t_c = t_end - t_start;
  // Peaks: the largest sample refined by the parabola through it and its neighbours (removes the
  // O(dt^2) sampling error, which would otherwise depend on the contact phase).
  auto peak = [](const std::vector<double>& y) {
    const auto k = std::max_element(y.begin(), y.end()) - y.begin();
    if (k == 0 || k + 1 >= static_cast<long>(y.size())) return y[k];
    return phys::parabolic_peak(y[k - 1], y[k], y[k + 1]);
  };
  r.delta_max = peak(d_in);
  r.f_max = peak(f_in);
  const Particles& p = sim.particles();
  const std::size_t i = phys::find_id(p, id_of[0]);
  if (wall) {
    r.e = p.v[i].z() / c.v;
  } else {
    const std::size_t j = phys::find_id(p, id_of[1]);
    r.e = sign * (p.v[j].x() - p.v[i].x()) / c.v;
  }
  for (int q = 0; q < (wall ? 1 : 2); ++q) {
    const std::size_t k = phys::find_id(p, id_of[q]);
    r.v_final[q] = p.v[k];
    r.w_final[q] = p.omega[k];
    r.x_final[q] = p.x[k];
  }
  return r;
}

const double kPhases[] = {0.0, 0.25, 0.5, 0.75};

// Printed digits of the physics.md 3(a) table: delta_max in um with two decimals, F_max to three
// significant digits, t_c to four.
bool near_printed_sig(double exact, double printed, int digits) {
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(printed))) - (digits - 1));
  return std::abs(exact - printed) <= 0.5 * unit * (1 + 1e-9);
}

// delta_max, F_max and t_c against the closed forms of physics.md 2 (delta_max =
// (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), F_max = K delta_max^1.5, t_c = 2.94328 delta_max / v), and
// those against the printed table; e = 1 and E_kin + U_n conserved through the contact; for every
// row at contact phases 0, 1/4, 1/2, 3/4 of a step, at dt = t_c / 100. (One test over the rows:
// each ctest case costs a process start with MPI initialisation, far more than the impacts.)
// Measured worst over rows and phases (printed; the same for every row, as dt / t_c is): relative
// errors delta_max 4.9e-5, F_max 7.3e-5, t_c 5.4e-5, |e - 1| 7.5e-6, energy 1.55e-4 (pairs of
// equal masses and walls; 3.5e-5 for L-S). Bounds about 1.5x those. (Before the phase sweep:
// 1 % against the table and 1e-3 for e and energy, at phase 0 only.)
TEST(HertzImpact, MatchesHertzTableAndConservesEnergy) {
  const double b_delta = 7.5e-5, b_force = 1.1e-4, b_tc = 8e-5, b_e = 1.2e-5, b_energy = 2.5e-4;
  double w_delta = 0, w_force = 0, w_tc = 0, w_e = 0, w_energy = 0;
  for (const ImpactCase& c : kTable) {
    SCOPED_TRACE(c.name);
    const double ms = phys::m_star(c.a, c.b), rs = phys::r_star(c.a, c.b);
    const double delta = phys::hertz_delta_max(ms, rs, c.v);
    const double force = phys::hertz_force(rs, delta);
    const double tc = phys::hertz_contact_time(ms, rs, c.v);
    // The table itself against the closed forms (catches a mistyped row).
    EXPECT_NEAR(delta, c.delta_max, 0.005e-6 * (1 + 1e-9)) << "table delta_max";
    EXPECT_TRUE(near_printed_sig(force, c.f_max, 3)) << "table F_max " << force;
    EXPECT_TRUE(near_printed_sig(tc, c.t_c, 4)) << "table t_c " << tc;
    for (double phase : kPhases) {
      RunOptions o;
      o.dt = c.t_c / 100.0;
      o.phase = phase;
      const ImpactResult r = run_impact(c, o);
      const double ed = std::abs(r.delta_max / delta - 1), ef = std::abs(r.f_max / force - 1);
      const double et = std::abs(r.t_c / tc - 1), ee = std::abs(r.e - 1);
      EXPECT_LE(ed, b_delta) << "peak overlap, phase " << phase;
      EXPECT_LE(ef, b_force) << "peak force, phase " << phase;
      EXPECT_LE(et, b_tc) << "contact time, phase " << phase;
      EXPECT_LE(ee, b_e) << "restitution of an undamped impact, phase " << phase;
      EXPECT_LE(r.energy_error, b_energy)
          << "E_kin + U_n drift through the contact, phase " << phase;
      w_delta = std::max(w_delta, ed);
      w_force = std::max(w_force, ef);
      w_tc = std::max(w_tc, et);
      w_e = std::max(w_e, ee);
      w_energy = std::max(w_energy, r.energy_error);
      std::printf("%-10s phase %.2f: delta_max %+.2e  F_max %+.2e  t_c %+.2e  |e-1| %.2g  "
                  "dE/E %.2g\n",
                  c.name, phase, r.delta_max / delta - 1, r.f_max / force - 1, r.t_c / tc - 1, ee,
                  r.energy_error);
    }
  }
  std::printf("worst over rows and phases: delta_max %.2e, F_max %.2e, t_c %.2e, |e-1| %.2e, "
              "dE/E %.2e\n",
              w_delta, w_force, w_tc, w_e, w_energy);
}

// At the recommended production step (5e-6 s) velocity Verlet gives |e - 1| < 5e-4 for every
// pair up to 3 m/s (physics.md 3(a)), at every contact phase. The error is second order in
// dt / t_c and its sign and size depend on the phase; per-pair bounds, ~1.5x the worst phase
// measured (SS 4.0e-4 at phase 0, LS 1.65e-4, LL 2.4e-5, SWall 2.4e-4, LWall 2.4e-5), but never
// above physics.md's 5e-4 (SS: 1.25x).
TEST(HertzImpact, RecommendedStepRestitutionAt3ms) {
  const ImpactCase cases[] = {{"SS_3", 0, 0, 3.0, 0, 0, 1.09e-4},
                              {"LS_3", 1, 0, 3.0, 0, 0, 1.30e-4},
                              {"LL_3", 1, 1, 3.0, 0, 0, 2.72e-4},
                              {"SWall_3", 0, kWall, 3.0, 0, 0, 1.25e-4},
                              {"LWall_3", 1, kWall, 3.0, 0, 0, 3.12e-4}};
  const double bounds[] = {5e-4, 2.5e-4, 4e-5, 3.5e-4, 4e-5};
  for (std::size_t n = 0; n < std::size(cases); ++n) {
    const ImpactCase& c = cases[n];
    const double bound = bounds[n];
    double worst = 0;
    for (double phase : kPhases) {
      RunOptions o;
      o.dt = 5e-6;
      o.phase = phase;
      const ImpactResult r = run_impact(c, o);
      EXPECT_LE(std::abs(r.e - 1.0), bound) << c.name << ", phase " << phase;
      worst = std::max(worst, std::abs(r.e - 1.0));
      std::printf("%-8s dt = 5e-6, phase %.2f: e - 1 = %+.2e\n", c.name, phase, r.e - 1);
    }
    std::printf("%-8s dt = 5e-6: worst phase |e - 1| = %.2e\n", c.name, worst);
  }
}

// The force on j is the exact negation of the force on i at every step (bitwise, up to the sign
// of zero), so the L-S pair conserves momentum exactly up to the round-off of the velocity
// updates v += (dt/2m) f: each step changes P by at most 2 eps = 4.4e-16 of sum |m v| (measured
// 2.16e-16 at every phase and speed; the bound was 1e-15). (The accumulated
// drift over a contact is a random walk of such round-offs; it is printed, not asserted.)
TEST(HertzImpact, LargeSmallMomentumExact) {
  for (int k = 0; k < 3; ++k) {
    const ImpactCase& c = kTable[6 + k];
    for (double phase : kPhases) {
      RunOptions o;
      o.dt = c.t_c / 100.0;
      o.phase = phase;
      const ImpactResult r = run_impact(c, o);
      EXPECT_TRUE(r.third_law_exact) << c.name << ", phase " << phase;
      EXPECT_LE(r.momentum_step_error, 4.4e-16) << c.name << ", phase " << phase;
      std::printf("%s phase %.2f: momentum change per step <= %.3g, accumulated <= %.3g "
                  "(relative)\n",
                  c.name, phase, r.momentum_step_error, r.momentum_drift);
    }
  }
}

// Listing the two particles in the other order in scene.particles (so the ids, and with them the
// canonical orientation of the pair, swap) must give bitwise the same motion of each particle.
TEST(HertzImpact, SwappingParticleOrderIsBitwiseIdentical) {
  for (const ImpactCase& c : kTable) {
    if (c.b == kWall) continue;
    const ImpactResult r1 = run_impact(c, RunOptions{c.t_c / 100.0, false, false});
    const ImpactResult r2 = run_impact(c, RunOptions{c.t_c / 100.0, true, false});
    for (int q = 0; q < 2; ++q) {
      EXPECT_TRUE(phys::same_bits(r1.v_final[q], r2.v_final[q]))
          << c.name << " particle " << q << ": " << r1.v_final[q].transpose() << " vs "
          << r2.v_final[q].transpose();
      EXPECT_TRUE(phys::same_bits(r1.x_final[q], r2.x_final[q])) << c.name << " particle " << q;
    }
  }
}

// The same with the full paper law (damped Hertz, Mindlin, rolling torque) in an oblique,
// spinning L-S impact: the tangential history, both torques and the rolling torque must not
// depend on which particle the pair calls i (positions, velocities and spins bit for bit).
TEST(HertzImpact, SwappingParticleOrderIsBitwiseIdenticalFullLaw) {
  const double dt = 1e-6;
  auto run = [&](bool swap) {
    Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
    std::vector<ParticleSpec> parts = {
        scenes::particle(1, Vec3(-0.00251, 0, 0), Vec3(0.5, 0.2, 0), Vec3(0, 0, 30)),
        scenes::particle(0, Vec3(0.00101, 0.0008, 0), Vec3(-0.5, -0.1, 0.05), Vec3(10, 0, -5))};
    if (swap) std::swap(parts[0], parts[1]);
    s.particles = parts;
    Simulation sim(s, Comm());
    sim.run_steps(400); // approach, an oblique contact of ~150 steps, separation
    const Particles& p = sim.particles();
    std::vector<Vec3> out;
    for (ParticleId id : {swap ? 1 : 0, swap ? 0 : 1}) { // the large particle first
      const std::size_t k = phys::find_id(p, id);
      out.insert(out.end(), {p.x[k], p.v[k], p.omega[k]});
    }
    return out;
  };
  const std::vector<Vec3> a = run(false), b = run(true);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT((a[2] - Vec3(0, 0, 30)).norm(), 1.0) << "the contact must have changed the spin";
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_TRUE(phys::same_bits(a[k], b[k]))
        << "entry " << k << ": " << a[k].transpose() << " vs " << b[k].transpose();
}

// The mirror image (x -> -x) of an impact is the mirror image of the impact, bit for bit.
TEST(HertzImpact, MirroredImpactIsBitwiseMirrored) {
  for (const ImpactCase& c : kTable) {
    if (c.b == kWall) continue;
    const ImpactResult r1 = run_impact(c, RunOptions{c.t_c / 100.0, false, false});
    const ImpactResult r2 = run_impact(c, RunOptions{c.t_c / 100.0, false, true});
    for (int q = 0; q < 2; ++q) {
      const Vec3 mv(-r2.v_final[q].x(), r2.v_final[q].y(), r2.v_final[q].z());
      EXPECT_TRUE(phys::same_bits(r1.v_final[q], mv))
          << c.name << " particle " << q << ": " << r1.v_final[q].transpose() << " vs "
          << mv.transpose();
    }
  }
}

} // namespace
