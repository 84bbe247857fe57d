// A sphere launched without spin along a horizontal floor under gravity (physics.md 3(c)): it
// slides, decelerating at mu g while friction spins it up, until v = omega R'; then it rolls.
// Rigid theory: v* = (5/7) v0 without rolling friction and 0.6962 v0 with mu_r = 0.05 R (the
// rolling torque acts from the start), for both sizes.
//
// Settling: the sphere starts at its static Hertz overlap delta_s = (m g / K)^(2/3) under its own
// weight, with zero vertical velocity, so there is no bounce (the forces of the initial state are
// evaluated before the first half-kick, Simulation::prime_forces); what is left of the transient
// (the overlap is the static one only to round-off) the normal damping removes within a few
// normal periods.
//
// Measurement: straight lines are fitted to v(t) in the sliding phase and in the rolling phase
// (away from the transition, where the Mindlin spring engages over a few tangential periods) and
// intersected; v* is the velocity at the intersection. This is insensitive to the transient.
//
// Step: dt = 1e-5 s. The stiffest mode is the tangential one of the resting small sphere:
// k_n = 2 E* sqrt(R delta_s) = 188 N/m, omega_t = sqrt(3.5 * 0.8235 k_n / m) = 1.2e4 rad/s, a
// period of 0.52 ms = 52 steps (the large sphere: 1.1 ms).
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr double kMu = 0.6;
constexpr double kDt = 1e-5;

struct SlideResult {
  double v_star = 0;      // velocity at the end of sliding (line intersection)
  double t_star = 0;      // time at the end of sliding
  double slide_slope = 0; // dv/dt while sliding
  double roll_slope = 0;  // dv/dt while rolling
  double final_slip = 0;  // |v - omega R'| at the end of the run
  // Rigid-body values with the arm R' = R - delta/2 (physics.md 3(c) has R):
  double v_star_expect = 0, t_star_expect = 0, roll_expect = 0;
};

SlideResult slide(int species, double v0, bool rolling_friction) {
  Scene s = phys::box_scene(kDt, Vec3(-0.02, -0.02, -0.02), Vec3(0.25, 0.02, 0.02));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.contact.mu_pw = kMu;
  s.contact.rolling = rolling_friction ? RollingModel::ConstantTorque : RollingModel::Off;
  s.contact.rolling_coefficient_pw = 0.025; // mu_r = 0.025 d = 0.05 R
  s.walls = {scenes::floor_wall(0.0)};
  const double r = phys::radius(species), m = phys::mass(species);
  const double delta = phys::static_overlap(species, m * phys::kG0);
  s.particles = {scenes::particle(species, Vec3(0, 0, r - delta), Vec3(v0, 0, 0))};

  // Expected end of sliding with the arm R' = R - delta/2 (only used to place the fit windows).
  const double rp = r - 0.5 * delta, mur = rolling_friction ? 0.05 * r : 0.0;
  const double m_over_i = 1.0 / (0.4 * r * r);
  const double t_star = v0 / (phys::kG0 * (kMu + (kMu * rp * rp - mur * rp) * m_over_i));

  Simulation sim(s, Comm());
  std::vector<double> ts, vs, tr, vr;
  const double t_end = t_star + 0.05;
  while (sim.time() < t_end) {
    sim.step();
    const double t = sim.time();
    const double v = sim.particles().v[0].x();
    if (t > 0.1 * t_star && t < 0.8 * t_star) {
      ts.push_back(t);
      vs.push_back(v);
    }
    if (t > t_star + 0.01) {
      tr.push_back(t);
      vr.push_back(v);
    }
  }
  const phys::LineFit fs = phys::fit_line(ts, vs), fr = phys::fit_line(tr, vr);
  SlideResult res;
  res.t_star = (fr.intercept - fs.intercept) / (fs.slope - fr.slope);
  res.v_star = fs.at(res.t_star);
  res.slide_slope = fs.slope;
  res.roll_slope = fr.slope;
  const Particles& p = sim.particles();
  res.final_slip = std::abs(p.v[0].x() - p.omega[0].y() * rp);
  // Rigid-body expectations with the arm R' (only R' differs from physics.md 3(c), by O(delta/R)).
  res.t_star_expect = t_star;
  res.v_star_expect = v0 - kMu * phys::kG0 * t_star;
  res.roll_expect = -phys::kG0 * mur / rp / (1.0 + 0.4 * r * r / (rp * rp));
  std::printf("species %d, rolling friction %d: v*/v0 = %.7f (%.7f, %+.2e), t* = %.7f s (%.7f, "
              "%+.2e), sliding a = %.7f (%+.2e), rolling a = %.7f m/s^2 (%.7f), final slip %.2g "
              "m/s\n",
              species, rolling_friction ? 1 : 0, res.v_star / v0, res.v_star_expect / v0,
              res.v_star / res.v_star_expect - 1, res.t_star, t_star, res.t_star / t_star - 1,
              res.slide_slope, res.slide_slope / (-kMu * phys::kG0) - 1, res.roll_slope,
              res.roll_expect, res.final_slip);
  std::printf("  rolling a - expected = %.3e m/s^2 (relative %.2e)\n",
              res.roll_slope - res.roll_expect,
              res.roll_expect != 0 ? res.roll_slope / res.roll_expect - 1 : 0.0);
  return res;
}

struct Case {
  const char* name;
  int species;
};
const Case kSizes[] = {{"small", 0}, {"large", 1}};

// Measured (printed): without rolling friction the engine reproduces the rigid-body values with
// the arm R' to round-off (v*, t*, sliding deceleration within 1.5e-13 relative, rolling
// deceleration 1e-26 m/s^2, final slip 1.1e-16 m/s = 1 ulp of v); the Coulomb force is exactly
// mu m g at the static overlap, so there is nothing else to measure. Those bounds are set at the
// round-off level (1e-12 relative, 1e-15 m/s for the slip: ~10 ulp) rather than 1.5x a round-off
// residue. With rolling friction: v* +2.7e-6, t* -6.1e-6 (the Mindlin spring's release at the
// end of sliding), rolling deceleration 1.9e-11; bounds 1.5x. (All were 1 % or 2 %, and the
// slip 1e-3 v0.)
constexpr double kRoundOff = 1e-12;
constexpr double kSlipBound = 1e-15; // m/s

// No rolling friction: v* = 5/7 v0 (rigid, arm R; O(delta/R) with R'), sliding deceleration
// mu g; afterwards it rolls without loss.
TEST(SlidingToRolling, FiveSeventhsWithoutRollingFriction) {
  const double v0 = 1.0;
  for (const Case& c : kSizes) {
    const SlideResult r = slide(c.species, v0, false);
    // physics.md 3(c) with the arm R: differs from the R' value by O(delta/R) <= 5.4e-4 (large).
    EXPECT_NEAR(r.v_star_expect, 5.0 / 7.0 * v0, 1e-3 * v0) << c.name;
    EXPECT_NEAR(r.t_star_expect, 2.0 * v0 / (7.0 * kMu * phys::kG0), 1e-3 * 0.04854) << c.name;
    EXPECT_NEAR(r.v_star, r.v_star_expect, kRoundOff * v0) << c.name;
    EXPECT_NEAR(r.slide_slope, -kMu * phys::kG0, kRoundOff * kMu * phys::kG0) << c.name;
    EXPECT_NEAR(r.t_star, r.t_star_expect, kRoundOff * r.t_star_expect) << c.name;
    EXPECT_NEAR(r.roll_slope, 0.0, kRoundOff * 0.350) << c.name << ": no rolling friction, no loss";
    EXPECT_LT(r.final_slip, kSlipBound) << c.name << ": rolls without slip";
  }
}

// Rolling friction mu_r = 0.05 R from the start: t* = v0 / (g (3.5 mu - 2.5 mu_r/R)) and
// v* = v0 (1 - mu / (3.5 mu - 2.5 mu_r/R)) = 0.6962 v0 (arm R; the test uses R'); afterwards the
// rolling deceleration (5/7)(mu_r/R) g = 0.350 m/s^2 (R' in the test).
TEST(SlidingToRolling, WithRollingFriction) {
  const double v0 = 1.0;
  const double v_star = v0 * (1.0 - kMu / (3.5 * kMu - 2.5 * 0.05));
  const double t_star = v0 / (phys::kG0 * (3.5 * kMu - 2.5 * 0.05));
  EXPECT_NEAR(v_star, 0.6962 * v0, 1e-4);
  for (const Case& c : kSizes) {
    const SlideResult r = slide(c.species, v0, true);
    EXPECT_NEAR(r.v_star_expect, v_star, 1e-3 * v_star) << c.name << ": R' vs R";
    EXPECT_NEAR(r.t_star_expect, t_star, 1e-3 * t_star) << c.name << ": R' vs R";
    EXPECT_NEAR(r.roll_expect, -0.350, 5e-4) << c.name << ": R' vs R, three digits";
    EXPECT_NEAR(r.v_star, r.v_star_expect, 4e-6 * r.v_star_expect) << c.name;
    EXPECT_NEAR(r.slide_slope, -kMu * phys::kG0, kRoundOff * kMu * phys::kG0) << c.name;
    EXPECT_NEAR(r.t_star, r.t_star_expect, 9e-6 * r.t_star_expect) << c.name;
    EXPECT_NEAR(r.roll_slope, r.roll_expect, 3e-11 * 0.350) << c.name;
    EXPECT_LT(r.final_slip, kSlipBound) << c.name << ": rolls without slip";
  }
}

// The tangential contact mode of a sphere resting on the floor (physics.md 1.4 and 2), which is
// what the tangential damping constant c_t sets: a small horizontal kick v0 (no spin, rolling
// friction off) leaves the contact point slipping at v0; the Mindlin spring k_t0 = 8 G* sqrt(R
// delta_s) with its damping c_t 2 sqrt(m* k_t) turns that into a damped oscillation of the slip
// s = x - R' theta, with
//   s'' = -kappa (k_t s + c s'),  kappa = 1/m + R'^2/I,
// so omega_0^2 = kappa k_t0 and the damping ratio zeta = c_t sqrt(m kappa) = c_t sqrt(1 + m R'^2
// / I) = 0.561 for c_t = 0.3 (the same for both sizes; it does not depend on k_t, so the
// sqrt(1 - x) in k_t and in the damping cancel). The wall force F_x = -(k_t s + c s') is a damped
// sinusoid too: successive extrema are pi / omega_d apart, omega_d = omega_0 sqrt(1 - zeta^2),
// and shrink by exp(-pi zeta / sqrt(1 - zeta^2)) = 0.119. v0 = 1e-5 m/s keeps |delta_t| below
// 0.3 % of delta_t,max, where the spring is linear to 1e-3. Step 1e-6 s: 100-400 steps per
// half-period. A wrong c_t (e.g. 1.1x in MaterialTable: zeta 0.617, ratio 0.085) fails this by far.
struct TangentialMode {
  double ratio = 0;       // |F at 2nd extremum| / |F at 1st|
  double half_period = 0; // time between them
  double ratio_expect = 0, half_period_expect = 0;
};

TangentialMode tangential_mode(int species) {
  const double dt = 1e-6, v0 = 1e-5;
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.contact.mu_pw = kMu;
  s.contact.ct = 0.3;
  s.contact.rolling = RollingModel::Off;
  s.walls = {scenes::floor_wall(0.0)};
  const double r = phys::radius(species), m = phys::mass(species), inertia = phys::inertia(species);
  const double delta = phys::static_overlap(species, m * phys::kG0);
  s.particles = {scenes::particle(species, Vec3(0, 0, r - delta), Vec3(v0, 0, 0))};
  const double rp = r - 0.5 * delta;
  const double kappa = 1.0 / m + rp * rp / inertia;
  const double kt0 = 8.0 * phys::g_star() * std::sqrt(r * delta);
  const double zeta = 0.3 * std::sqrt(m * kappa);
  const double omega_d = std::sqrt(kappa * kt0) * std::sqrt(1.0 - zeta * zeta);
  TangentialMode res;
  res.ratio_expect = std::exp(-phys::kPiD * zeta / std::sqrt(1.0 - zeta * zeta));
  res.half_period_expect = phys::kPiD / omega_d;

  Simulation sim(s, Comm());
  std::vector<double> f{sim.particles().f[0].x()};
  std::vector<double> t_ext, f_ext; // extrema, refined by a parabola
  const long n = static_cast<long>(4.0 * res.half_period_expect / dt);
  for (long k = 0; k < n && f_ext.size() < 3; ++k) {
    sim.step();
    f.push_back(sim.particles().f[0].x());
    const std::size_t j = f.size() - 2; // candidate extremum
    // Skip the start: the kick is not an extremum of the continuous F_x (dF/dt = -v0 k_t (1 -
    // 4 zeta^2) there), but the first steps' half-step damping makes a spurious one at t ~ dt.
    if (j >= 1 && static_cast<double>(j) * dt > 0.25 * res.half_period_expect &&
        (f[j] - f[j - 1]) * (f[j + 1] - f[j]) < 0) {
      const double a = f[j - 1], b = f[j], c = f[j + 1];
      const double curv = a - 2 * b + c;
      const double off = 0.5 * (a - c) / curv; // vertex offset in steps
      t_ext.push_back((static_cast<double>(j) + off) * dt);
      f_ext.push_back(b - (c - a) * (c - a) / (8.0 * curv));
    }
  }
  EXPECT_EQ(f_ext.size(), 3u) << "species " << species << ": three extrema of F_x";
  if (f_ext.size() < 3) return res;
  res.ratio = std::abs(f_ext[1] / f_ext[0]);
  res.half_period = t_ext[1] - t_ext[0];
  std::printf(
      "species %d tangential mode: extrema ratio %.6f (expected %.6f, %+.2e), half period "
      "%.6e s (expected %.6e, %+.2e); next pair: ratio %.6f, half period %.6e s; extrema F_x "
      "%.3e, %.3e, %.3e N\n",
      species, res.ratio, res.ratio_expect, res.ratio / res.ratio_expect - 1, res.half_period,
      res.half_period_expect, res.half_period / res.half_period_expect - 1,
      std::abs(f_ext[2] / f_ext[1]), t_ext[2] - t_ext[1], f_ext[0], f_ext[1], f_ext[2]);
  return res;
}

// Measured: extrema ratio -1.04e-2 (small), -4.9e-3 (large); half period -1.9e-3, -8.6e-4; the
// next pair of extrema gives the same to 5e-5, so the mode is linear. The errors are first order
// in dt / (half period) (3.2e-3 small, 1.5e-3 large): 3.3 x that for the ratio, 0.59 x for the half
// period, for both sizes (the damping uses the half-step slip velocity, physics.md 8.3). Bounds
// 1.5x: 5 and 0.9 times dt / (half period). c_t 1 % off moves the ratio by 3 %.
TEST(TangentialMode, DampingRatioAndPeriodOnTheFloor) {
  for (const Case& c : kSizes) {
    const TangentialMode m = tangential_mode(c.species);
    const double step_ratio = 1e-6 / m.half_period_expect;
    EXPECT_NEAR(m.ratio, m.ratio_expect, 5.0 * step_ratio * m.ratio_expect) << c.name << ": c_t";
    EXPECT_NEAR(m.half_period, m.half_period_expect, 0.9 * step_ratio * m.half_period_expect)
        << c.name << ": k_t0 and c_t";
  }
}

} // namespace
