// Head-on Hertz impacts without damping or friction (physics.md 3(a)): peak overlap, peak force
// and contact time against the table, energy conservation through the contact, exact momentum
// for the unequal pair, and symmetry under relabelling and mirroring.
//
// Step: dt = t_c / 100 of the case being run (physics.md 3: dt <= t_c/50). The contact time is
// taken from the interpolated zero crossings of the overlap (free flight on both sides is linear
// in t), so the step does not quantise it; t_c/100 keeps the velocity-Verlet energy error of the
// contact (~(omega dt)^2/8) a few 1e-4, below the 1e-3 assertion.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cstdio>
#include <gtest/gtest.h>
#include <string>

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
struct RunOptions {
  double dt = 0;
  bool swap = false;
  bool mirror = false;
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
  const double gap = 3.0 * c.v * dt; // contact starts within the first few steps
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
  for (long k = 0; k < max_steps && after_end < 5; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    const double d = overlap(p);
    const double t = sim.time();
    if (t_start < 0 && d > 0) t_start = t - dt * d / (d - prev);
    if (t_start >= 0 && t_end < 0 && d <= 0) t_end = t - dt * d / (d - prev);
    if (t_end >= 0) ++after_end;
    r.delta_max = std::max(r.delta_max, d);
    const std::size_t i = phys::find_id(p, id_of[0]);
    r.f_max = std::max(r.f_max, p.f[i].norm());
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

// delta_max, F_max and t_c within 1 % of physics.md 3(a); e = 1 +- 1e-3; E_kin + U_n
// conserved to 1e-3 through the contact. (One test over the 15 rows: each ctest case costs a
// process start with MPI initialisation, far more than the 15 impacts.)
TEST(HertzImpact, MatchesHertzTableAndConservesEnergy) {
  for (const ImpactCase& c : kTable) {
    SCOPED_TRACE(c.name);
    const ImpactResult r = run_impact(c, RunOptions{c.t_c / 100.0});
    EXPECT_NEAR(r.delta_max, c.delta_max, 0.01 * c.delta_max) << "peak overlap, m";
    EXPECT_NEAR(r.f_max, c.f_max, 0.01 * c.f_max) << "peak force, N";
    EXPECT_NEAR(r.t_c, c.t_c, 0.01 * c.t_c) << "contact time, s";
    EXPECT_NEAR(r.e, 1.0, 1e-3) << "restitution of an undamped impact";
    EXPECT_LE(r.energy_error, 1e-3) << "E_kin + U_n drift through the contact";
    std::printf("%-10s delta_max %.5g (%.5g)  F_max %.5g (%.5g)  t_c %.5g (%.5g)  |e-1| %.2g  "
                "dE/E %.2g\n",
                c.name, r.delta_max, c.delta_max, r.f_max, c.f_max, r.t_c, c.t_c, std::abs(r.e - 1),
                r.energy_error);
    // The table itself against the closed forms of physics.md 2 (catches a mistyped row).
    const double ms = phys::m_star(c.a, c.b), rs = phys::r_star(c.a, c.b);
    EXPECT_NEAR(phys::hertz_delta_max(ms, rs, c.v), c.delta_max, 1e-3 * c.delta_max);
    EXPECT_NEAR(phys::hertz_contact_time(ms, rs, c.v), c.t_c, 1e-3 * c.t_c);
  }
}

// At the recommended production step (5e-6 s) velocity Verlet gives |e - 1| < 5e-4 for every
// pair up to 3 m/s (physics.md 3(a)).
TEST(HertzImpact, RecommendedStepRestitutionAt3ms) {
  const ImpactCase cases[] = {{"SS_3", 0, 0, 3.0, 0, 0, 1.09e-4},
                              {"LS_3", 1, 0, 3.0, 0, 0, 1.30e-4},
                              {"LL_3", 1, 1, 3.0, 0, 0, 2.72e-4},
                              {"SWall_3", 0, kWall, 3.0, 0, 0, 1.25e-4},
                              {"LWall_3", 1, kWall, 3.0, 0, 0, 3.12e-4}};
  for (const ImpactCase& c : cases) {
    const ImpactResult r = run_impact(c, RunOptions{5e-6});
    EXPECT_NEAR(r.e, 1.0, 5e-4) << c.name;
    std::printf("%-8s dt = 5e-6: |e - 1| = %.2g\n", c.name, std::abs(r.e - 1));
  }
}

// The force on j is the exact negation of the force on i at every step (bitwise, up to the sign
// of zero), so the L-S pair conserves momentum exactly up to the round-off of the velocity
// updates v += (dt/2m) f: each step changes P by at most 1e-15 of sum |m v|. (The accumulated
// drift over a contact is a random walk of such round-offs; it is printed, not asserted.)
TEST(HertzImpact, LargeSmallMomentumExact) {
  for (int k = 0; k < 3; ++k) {
    const ImpactCase& c = kTable[6 + k];
    const ImpactResult r = run_impact(c, RunOptions{c.t_c / 100.0});
    EXPECT_TRUE(r.third_law_exact) << c.name;
    EXPECT_LE(r.momentum_step_error, 1e-15) << c.name;
    std::printf("%s: momentum change per step <= %.3g, accumulated <= %.3g (relative)\n", c.name,
                r.momentum_step_error, r.momentum_drift);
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
