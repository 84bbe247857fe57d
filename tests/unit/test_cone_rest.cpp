// A sphere released at rest on the inside face of a hopper cone (apex down, face at angle theta
// from the horizontal), under gravity g = 9.81 m/s^2 down. What the law predicts, physically:
//
//  * A sphere is not a block: with no rolling resistance it rolls down any slope without slip
//    (a = (5/7) g sin th, friction needed only (2/7) tan th), so "at rest iff tan th <= mu_s"
//    cannot hold on its own.
//  * Rolling resistance (constant torque, mu_r = 0.05 R) can hold the spin only while
//    tan th <= mu_r/R, i.e. below 2.862 deg (physics.md 1.5). There the rolling mode is locked
//    and the sphere behaves like a block: it stays at rest iff tan th <= mu_s, and slides
//    without spinning at a = g (sin th - mu_s cos th) otherwise.
//  * Above 2.862 deg it rolls, even if tan th < mu_s: without slip at
//    a = g (sin th - (mu_r/R') cos th) / (1 + I/(m R'^2)) while the friction needed,
//    (2/7) tan th + (5/7) mu_r/R, is below mu_s; rolling and sliding at a = g (sin th - mu_s cos
//    th) when it is not.
//  * In every case the wall's normal force is m g cos th (no acceleration normal to the straight
//    meridian).
//
// Cases: theta = 2 deg (below the rolling-resistance angle) with mu_s = 0.6 (stays), mu_s = 0.02
// (tan 2 deg = 0.0349 > mu_s: slides) and with rolling friction off (rolls); theta = 25 deg
// (tan = 0.466) with mu_s = 0.6 (> tan th, yet it rolls) and mu_s = 0.1 (friction needed 0.169 >
// mu_s: rolls and slides). The wall force is taken from Particles::f minus m g (the sphere has no
// other contact) and resolved along the face's inward normal (-sin th, 0, cos th) and up-slope
// direction (cos th, 0, sin th) at the sphere's azimuth (+x).
//
// Set-up: the sphere starts at its static overlap under m g cos th, at rest, so it does not
// bounce. Step 1e-5 s: the resting contact's fastest (tangential) mode has a period of 1.1 ms for
// the large sphere used here (physics.md 2 with k_n = 2 E* sqrt(R delta_s)).
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cstdio>
#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr double kDt = 1e-5;
constexpr int kLarge = 1;
constexpr double kR0 = 0.01, kR1 = 0.2; // cone bottom and top radii, m
constexpr double kStartRadius = 0.15;   // horizontal distance of the contact point from the axis
constexpr double kForceBound = 2e-12;   // relative
constexpr double kAccelBound = 1e-11;   // relative
constexpr double kSlipBound = 1e-14;    // relative, |omega| R' against |v| when rolling

struct ConeRun {
  double mean_speed = 0;  // mean |v| over the run
  double normal = 0;      // mean wall normal force over the window, N
  double friction_up = 0; // mean wall force along the up-slope direction, N
  double accel_down = 0;  // fitted down-slope acceleration over the window, m/s^2
  double spin_speed = 0;  // |omega| R' at the end
  double speed = 0;       // |v| at the end
};

ConeRun run_cone(double theta_deg, double mu, bool rolling, double t_from, double t_to) {
  const double th = theta_deg * phys::kPiD / 180.0;
  Scene s = phys::box_scene(kDt, Vec3(-0.22, -0.22, -0.02), Vec3(0.22, 0.22, 0.12));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.contact.mu_pw = mu;
  s.contact.rolling = rolling ? RollingModel::ConstantTorque : RollingModel::Off;
  s.contact.rolling_coefficient_pw = 0.025;
  ConeWall cone;
  cone.bottom_center = Vec3::Zero();
  cone.axis = Vec3::UnitZ();
  cone.bottom_radius = kR0;
  cone.top_radius = kR1;
  cone.height = (kR1 - kR0) * std::tan(th);
  s.walls = {WallSpec{"cone", cone}};
  const double r = phys::radius(kLarge), m = phys::mass(kLarge);
  const double delta = phys::static_overlap(kLarge, m * phys::kG0 * std::cos(th));
  const Vec3 n_in(-std::sin(th), 0, std::cos(th)), up(std::cos(th), 0, std::sin(th));
  const Vec3 contact(kStartRadius, 0, (kStartRadius - kR0) * std::tan(th));
  s.particles = {scenes::particle(kLarge, contact + (r - delta) * n_in)};

  Simulation sim(s, Comm());
  const Vec3 weight = m * s.gravity;
  ConeRun res;
  std::vector<double> t, vdown;
  long n_all = 0, n_win = 0;
  while (sim.time() < t_to) {
    sim.step();
    const Particles& p = sim.particles();
    res.mean_speed += p.v[0].norm();
    ++n_all;
    if (sim.time() >= t_from) {
      const Vec3 wall_force = p.f[0] - weight;
      res.normal += wall_force.dot(n_in);
      res.friction_up += wall_force.dot(up);
      ++n_win;
      t.push_back(sim.time());
      vdown.push_back(-p.v[0].dot(up));
    }
  }
  res.mean_speed /= static_cast<double>(n_all);
  res.normal /= static_cast<double>(n_win);
  res.friction_up /= static_cast<double>(n_win);
  res.accel_down = phys::fit_line(t, vdown).slope;
  const Particles& p = sim.particles();
  res.spin_speed = p.omega[0].norm() * (r - 0.5 * delta);
  res.speed = p.v[0].norm();
  std::printf("theta %.0f deg, mu_s %.2f, rolling %d: mean speed %.6g m/s, N/(m g cos) - 1 = "
              "%.3e, F_up/(m g sin) = %.8f, a_down = %.8f m/s^2, |w|R'/|v| = %.8f\n",
              theta_deg, mu, rolling ? 1 : 0, res.mean_speed,
              res.normal / (m * phys::kG0 * std::cos(th)) - 1,
              res.friction_up / (m * phys::kG0 * std::sin(th)), res.accel_down,
              res.speed > 0 ? res.spin_speed / res.speed : 0.0);
  return res;
}

double mg() {
  return phys::mass(kLarge) * phys::kG0;
}
double rad(double deg) {
  return deg * phys::kPiD / 180.0;
}
// Relative error, printed.
//
// Measured (printed): every force and acceleration equals its closed form to round-off (N and
// F_t within 4.6e-13, accelerations within 1.2e-12, relative); bounds at the round-off level, a
// few times that (they were 1 % and 2 %). Rolling without slip: |omega| R' = |v| to 1.3e-15
// (bound 1e-14, was 1e-3).
double rel(const char* what, double got, double expect) {
  std::printf("  %s: %.10g (expected %.10g, %+.2e)\n", what, got, expect, got / expect - 1);
  return got / expect - 1;
}

// 2 deg, mu_s = 0.6, rolling friction on: tan th <= mu_r/R and tan th <= mu_s, so it stays (mean
// speed < 1e-4 m/s over 1 s); normal force m g cos th and friction m g sin th within 1 %
// (averaged over the second half).
TEST(ConeRest, StaysBelowRollingAngleWhenTanBelowMu) {
  const ConeRun r = run_cone(2.0, 0.6, true, 0.5, 1.0);
  EXPECT_LT(r.mean_speed, 1e-4) << "mean speed, m/s";
  EXPECT_NEAR(rel("N", r.normal, mg() * std::cos(rad(2))), 0.0, kForceBound) << "N";
  EXPECT_NEAR(rel("F_t", r.friction_up, mg() * std::sin(rad(2))), 0.0, kForceBound) << "F_t";
}

// 2 deg, mu_s = 0.02 < tan th = 0.0349: the spin is locked by the rolling resistance, so it slides
// like a block at a = g (sin th - mu_s cos th) = 0.1463 m/s^2 (within 2 %), hardly spinning.
TEST(ConeRest, SlidesBelowRollingAngleWhenTanAboveMu) {
  const double th = rad(2), mu = 0.02;
  const ConeRun r = run_cone(2.0, mu, true, 0.05, 0.5);
  const double a = phys::kG0 * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(rel("a", r.accel_down, a), 0.0, kAccelBound) << "sliding acceleration, m/s^2";
  EXPECT_NEAR(rel("N", r.normal, mg() * std::cos(th)), 0.0, kForceBound) << "N";
  // Measured 6.7e-5 (the creep spin of physics.md 8.5 against a sliding speed of 0.07 m/s).
  EXPECT_LT(r.spin_speed, 1.5e-4 * r.speed) << "|omega| R' vs |v|: it slides, it does not roll";
}

// 2 deg, mu_s = 0.6, rolling friction off: nothing holds the spin, so it rolls (without slip)
// at a = g sin th / (1 + I/(m R'^2)) ~ (5/7) g sin th = 0.2445 m/s^2, although tan th << mu_s.
TEST(ConeRest, RollsWithoutRollingResistanceEvenIfTanBelowMu) {
  const double th = rad(2);
  const ConeRun r = run_cone(2.0, 0.6, false, 0.05, 0.5);
  const double rr = phys::radius(kLarge);
  const double rp = rr - 0.5 * phys::static_overlap(kLarge, mg() * std::cos(th));
  const double a = phys::kG0 * std::sin(th) / (1.0 + 0.4 * rr * rr / (rp * rp));
  EXPECT_NEAR(rel("a", r.accel_down, a), 0.0, kAccelBound) << "rolling acceleration, m/s^2";
  EXPECT_NEAR(rel("N", r.normal, mg() * std::cos(th)), 0.0, kForceBound) << "N";
  EXPECT_NEAR(rel("|w| R' / |v|", r.spin_speed, r.speed), 0.0, kSlipBound) << "rolls without slip";
}

// 25 deg, mu_s = 0.6 (> tan th = 0.466: a block would stay): above the rolling-resistance angle it
// rolls without slip at a = g (sin th - (mu_r/R') cos th) / (1 + I/(m R'^2)) = 2.644 m/s^2.
TEST(ConeRest, RollsAboveRollingAngleEvenIfTanBelowMu) {
  const double th = rad(25);
  const ConeRun r = run_cone(25.0, 0.6, true, 0.03, 0.15);
  const double rr = phys::radius(kLarge);
  const double rp = rr - 0.5 * phys::static_overlap(kLarge, mg() * std::cos(th));
  const double a = phys::kG0 * (std::sin(th) - 0.05 * rr / rp * std::cos(th)) /
                   (1.0 + 0.4 * rr * rr / (rp * rp));
  EXPECT_NEAR(rel("a", r.accel_down, a), 0.0, kAccelBound) << "rolling acceleration, m/s^2";
  EXPECT_NEAR(rel("N", r.normal, mg() * std::cos(th)), 0.0, kForceBound) << "N";
  EXPECT_NEAR(rel("|w| R' / |v|", r.spin_speed, r.speed), 0.0, kSlipBound) << "rolls without slip";
}

// 25 deg, mu_s = 0.1: the no-slip friction (2/7) tan th + (5/7) mu_r/R = 0.169 exceeds mu_s, so it
// slides while it spins up: a = g (sin th - mu_s cos th) = 3.257 m/s^2.
TEST(ConeRest, RollsAndSlidesWhenFrictionTooLow) {
  const double th = rad(25), mu = 0.1;
  EXPECT_GT(2.0 / 7.0 * std::tan(th) + 5.0 / 7.0 * 0.05, mu);
  const ConeRun r = run_cone(25.0, mu, true, 0.03, 0.15);
  const double a = phys::kG0 * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(rel("a", r.accel_down, a), 0.0, kAccelBound) << "sliding acceleration, m/s^2";
  EXPECT_NEAR(rel("N", r.normal, mg() * std::cos(th)), 0.0, kForceBound) << "N";
  EXPECT_LT(r.spin_speed, 0.9 * r.speed) << "the contact point slips";
  // Both the speed and the spin grow at constant rates from rest (friction mu_s N, rolling torque
  // mu_r N), so |w| R' / |v| = m R' (mu_s R' - mu_r) cos th / (I (sin th - mu_s cos th)).
  const double rr = phys::radius(kLarge);
  const double rp = rr - 0.5 * phys::static_overlap(kLarge, mg() * std::cos(th));
  const double ratio = phys::mass(kLarge) * rp * (mu * rp - 0.05 * rr) * std::cos(th) /
                       (phys::inertia(kLarge) * (std::sin(th) - mu * std::cos(th)));
  // Measured -6.5e-4 (the spring's loading delays the spin-up a little); bound 1e-3.
  EXPECT_NEAR(rel("|w| R' / |v|", r.spin_speed / r.speed, ratio), 0.0, 1e-3)
      << "spin-up while sliding";
}

} // namespace
