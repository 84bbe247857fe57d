// Constant-torque rolling friction (physics.md 1.5, 3(d), 8.4, 8.5, 8.7), mu_r = 0.025 d = 0.05 R
// for a sphere on a wall of its own material, both sizes:
//  * flat wall, pure rolling: a = -(5/7)(mu_r/R) g = -0.350 m/s^2; after the stop the sphere stays
//    put (|v|, |omega| < 1e-5 from 10 ms after the stop, for 0.5 s: the cap test; asserted much
//    tighter);
//  * incline (gravity tilted, the wall stays horizontal): at rest below theta_c = atan(mu_r/R) =
//    2.862 deg; above it a = g (sin th - (mu_r/R') cos th) / (1 + I/(m R'^2)) with the arm
//    R' = R - delta/2 (physics.md 8.7), i.e. (5/7) g (sin th - (mu_r/R) cos th) up to O(delta/R).
//
// Set-up: every run starts at the static overlap under the normal load (no bounce), either at
// rest or already rolling without slip (omega = v / R'). Step dt = 1e-5 s: the fastest mode, the
// tangential one of the resting small sphere, has a period of 0.52 ms = 52 steps (physics.md 2
// with k_n = 2 E* sqrt(R delta_s)).
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cstdio>
#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr double kDt = 1e-5;
constexpr double kMuROverR = 0.05; // mu_r / R = 0.025 d / R

struct Case {
  const char* name;
  int species;
};
const Case kSizes[] = {{"small", 0}, {"large", 1}};

// A sphere on the floor z = 0 under gravity of magnitude g tilted by theta towards +x.
Scene rolling_scene(int species, double theta_deg, const Vec3& v0, double x_extent) {
  Scene s = phys::box_scene(kDt, Vec3(-0.05, -0.02, -0.02), Vec3(x_extent, 0.02, 0.02));
  const double th = theta_deg * phys::kPiD / 180.0;
  s.gravity = phys::kG0 * Vec3(std::sin(th), 0, -std::cos(th));
  s.contact.mu_pw = 0.6;
  s.contact.rolling = RollingModel::ConstantTorque;
  s.contact.rolling_coefficient_pw = 0.025;
  s.walls = {scenes::floor_wall(0.0)};
  const double r = phys::radius(species), m = phys::mass(species);
  const double delta = phys::static_overlap(species, m * phys::kG0 * std::cos(th));
  const double rp = r - 0.5 * delta;
  s.particles = {scenes::particle(species, Vec3(0, 0, r - delta), v0, Vec3(0, v0.x() / rp, 0))};
  return s;
}

// Rolling acceleration down an incline with rolling friction, arm R' (derived in the header).
double incline_acceleration(int species, double theta_deg) {
  const double th = theta_deg * phys::kPiD / 180.0;
  const double r = phys::radius(species), m = phys::mass(species);
  const double rp = r - 0.5 * phys::static_overlap(species, m * phys::kG0 * std::cos(th));
  const double mur = kMuROverR * r;
  return phys::kG0 * (std::sin(th) - mur / rp * std::cos(th)) / (1.0 + 0.4 * r * r / (rp * rp));
}

// Flat wall: deceleration 0.350 m/s^2 once pure rolling is established (it starts rolling, and the
// fit skips the first 50 ms); then the stop, and 0.5 s at rest.
// Measured (printed): deceleration equal to the rigid-body value with R' to 3.1e-12 (relative);
// the first step with v <= 0 comes 2.4e-6 s (small) and 5.4e-6 s (large) after the exact stop
// time, i.e. within the step dt = 1e-5 s; at rest max |v| 5.7e-15 / 3.7e-9 m/s and max |omega|
// 5.4e-13 / 2.0e-7 rad/s (small / large). Bounds: 1e-11 for the deceleration (round-off level:
// the fit is exact here), one step for the stop, and 7e-9 m/s, 4e-7 rad/s at rest, ~2x the large
// sphere's residue (physics.md 3(d) asks only < ~1e-5; were 2 %, 2 % and 1e-5, 1e-5). Without
// the rolling cap the sphere at rest chatters at 2.7e-6 m/s and 2.7e-3 rad/s.
TEST(RollingFriction, FlatWallDecelerationAndStop) {
  const double v0 = 0.35; // stops after about 1 s
  for (const Case& c : kSizes) {
    Simulation sim(rolling_scene(c.species, 0.0, Vec3(v0, 0, 0), 0.3), Comm());
    std::vector<double> t, v;
    double t_stop = -1;
    while (t_stop < 0 && sim.time() < 2.0) {
      sim.step();
      const double vx = sim.particles().v[0].x();
      if (sim.time() > 0.05 && vx > 0.05 * v0) {
        t.push_back(sim.time());
        v.push_back(vx);
      }
      if (vx <= 0) t_stop = sim.time();
    }
    ASSERT_GT(t_stop, 0) << c.name << ": never stopped";
    const phys::LineFit f = phys::fit_line(t, v);
    const double a_expect = incline_acceleration(c.species, 0.0); // -(5/7)(mu_r/R') g
    EXPECT_NEAR(a_expect, -0.350, 5e-4);                          // printed to three digits
    EXPECT_NEAR(f.slope, a_expect, 1e-11 * 0.350) << c.name << ": rolling deceleration";
    const double t_expect = v0 / -a_expect;
    EXPECT_GE(t_stop, t_expect) << c.name << ": stopping time";
    EXPECT_LE(t_stop, t_expect + kDt) << c.name << ": stopping time";

    // The cap test (physics.md 3(d), 8.4): from 10 ms after the stop, for 0.5 s.
    sim.run_steps(static_cast<long>(0.01 / kDt));
    double v_max = 0, w_max = 0;
    for (long k = 0; k < static_cast<long>(0.5 / kDt); ++k) {
      sim.step();
      v_max = std::max(v_max, sim.particles().v[0].norm());
      w_max = std::max(w_max, sim.particles().omega[0].norm());
    }
    EXPECT_LT(v_max, 7e-9) << c.name << ": max |v| (m/s) at rest";
    EXPECT_LT(w_max, 4e-7) << c.name << ": max |omega| (rad/s) at rest";
    std::printf("%s: a = %.8f m/s^2 (expected %.8f, %+.2e), stop at %.6f s (%.6f, %+.2e), at "
                "rest: max |v| %.3g m/s, max |omega| %.3g rad/s\n",
                c.name, f.slope, a_expect, f.slope / a_expect - 1, t_stop, t_expect,
                t_stop / t_expect - 1, v_max, w_max);
  }
}

// 2 deg < theta_c = 2.862 deg: released at rest it does not start rolling (physics.md 3(d): mean
// speed over 1 s below 1e-4 m/s). What it does instead is the creep of physics.md 8.5: each step
// gravity adds a spin (5/2) g sin(theta) dt / R' (rolling and sliding are locked, the friction
// holds the contact point) and the capped rolling torque takes it out again in the next step, so
// the sphere creeps at v = (5/2) g sin(theta) dt = 8.559e-6 m/s without ever reversing its spin.
// Measured (printed): mean speed +0.07 % (small), +0.6 % (large) from that; after 0.1 s no
// reversal of omega_y, and max |omega| within 4e-4 of the creep spin v / R'. Bounds: 1 % for the
// mean speed, no reversal, max |omega| within 1e-3 of v / R'. Without the cap (torque mu_r F_cn
// always), the spin reverses every few steps (17 000 times in 0.9 s) and its peak is 2.2x the
// creep spin; the mean speed is 2.0 % (small) and 0.7 % (large) below the creep speed.
TEST(RollingFriction, InclineBelowCriticalAngleStaysAtRest) {
  EXPECT_NEAR(std::atan(kMuROverR) * 180.0 / phys::kPiD, 2.862, 5e-4);
  const double theta = 2.0 * phys::kPiD / 180.0;
  const double creep = 2.5 * phys::kG0 * std::sin(theta) * kDt;
  for (const Case& c : kSizes) {
    Simulation sim(rolling_scene(c.species, 2.0, Vec3::Zero(), 0.05), Comm());
    const double r = phys::radius(c.species);
    const double rp = r - 0.5 * phys::static_overlap(c.species, phys::mass(c.species) * phys::kG0 *
                                                                    std::cos(theta));
    double sum = 0, w_max_late = 0, prev_wy = 0;
    long reversals = 0;
    const long n = static_cast<long>(1.0 / kDt);
    for (long k = 0; k < n; ++k) {
      sim.step();
      const Particles& p = sim.particles();
      sum += p.v[0].norm();
      const double wy = p.omega[0].y();
      if (sim.time() > 0.1) {
        w_max_late = std::max(w_max_late, p.omega[0].norm());
        if (wy * prev_wy < 0) ++reversals;
      }
      prev_wy = wy;
    }
    const double mean = sum / static_cast<double>(n);
    EXPECT_LT(mean, 1e-4) << c.name << ": mean speed (m/s) over 1 s";
    EXPECT_NEAR(mean, creep, 0.01 * creep) << c.name << ": creep speed of physics.md 8.5";
    EXPECT_EQ(reversals, 0) << c.name << ": the capped rolling torque never reverses the spin";
    EXPECT_NEAR(w_max_late, creep / rp, 1e-3 * creep / rp) << c.name << ": max |omega| after 0.1 s";
    std::printf("%s at 2 deg: mean speed %.6g m/s (creep %.6g, %+.2e), after 0.1 s: max |omega| "
                "%.6g rad/s (creep / R' %.6g, %+.2e), %ld spin reversals\n",
                c.name, mean, creep, mean / creep - 1, w_max_late, creep / rp,
                w_max_late / (creep / rp) - 1, reversals);
  }
}

// Above theta_c it rolls at a = (5/7) g (sin th - (mu_r/R') cos th): 0.139, 0.872, 2.067 m/s^2 at
// 4, 10, 20 deg; measured over 0.05-0.3 s after a release from rest. Measured: the rigid-body
// value with R' to 1e-12 (relative) and a slip of <= 4.3e-16 |v| (round-off) at the end; bounds
// 1e-11 and 2e-15 |v| (were 2 % and 1e-3 |v|).
TEST(RollingFriction, InclineAboveCriticalAngleRolls) {
  const struct { double theta, a_table; } angles[] = {{4.0, 0.139}, {10.0, 0.872}, {20.0, 2.067}};
  for (const Case& c : kSizes) {
    for (const auto& ang : angles) {
      Simulation sim(rolling_scene(c.species, ang.theta, Vec3::Zero(), 0.15), Comm());
      std::vector<double> t, v;
      while (sim.time() < 0.3) {
        sim.step();
        if (sim.time() > 0.05) {
          t.push_back(sim.time());
          v.push_back(sim.particles().v[0].x());
        }
      }
      const double a = incline_acceleration(c.species, ang.theta);
      // The table has three decimals and the arm R (R' moves a by up to 2.2e-4 relative).
      EXPECT_NEAR(a, ang.a_table, 5e-4 + 3e-4 * ang.a_table) << "closed form vs physics.md 3(d)";
      const double slope = phys::fit_line(t, v).slope;
      EXPECT_NEAR(slope, a, 1e-11 * a) << c.name << " at " << ang.theta << " deg";
      std::printf("%s at %.0f deg: a = %.8f m/s^2 (expected %.8f, %+.2e)\n", c.name, ang.theta,
                  slope, a, slope / a - 1.0);
      // Pure rolling: the contact point does not slip.
      const Particles& p = sim.particles();
      const double rp =
          phys::radius(c.species) -
          0.5 * phys::static_overlap(c.species, phys::mass(c.species) * phys::kG0 *
                                                    std::cos(ang.theta * phys::kPiD / 180.0));
      const double slip = std::abs(p.v[0].x() - p.omega[0].y() * rp);
      EXPECT_LT(slip, 2e-15 * std::abs(p.v[0].x()))
          << c.name << " at " << ang.theta << " deg: slip";
      std::printf("%s at %.0f deg: slip / v = %.3g\n", c.name, ang.theta,
                  slip / std::abs(p.v[0].x()));
    }
  }
}

} // namespace
