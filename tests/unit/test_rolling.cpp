// Constant-torque rolling friction (physics.md 1.5, 3(d), 8.4, 8.5, 8.7), mu_r = 0.025 d = 0.05 R
// for a sphere on a wall of its own material, both sizes:
//  * flat wall, pure rolling: a = -(5/7)(mu_r/R) g = -0.350 m/s^2; after the stop the sphere stays
//    put (|v|, |omega| < 1e-5 from 10 ms after the stop, for 0.5 s: the cap test);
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

// Flat wall: deceleration 0.350 m/s^2 within 2 % once pure rolling is established (it starts
// rolling, and the fit skips the first 50 ms); then the stop, and 0.5 s at rest.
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
    EXPECT_NEAR(f.slope, a_expect, 0.02 * 0.350) << c.name << ": rolling deceleration";
    EXPECT_NEAR(t_stop, v0 / 0.350, 0.02 * v0 / 0.350) << c.name << ": stopping time";

    // The cap test (physics.md 3(d), 8.4): from 10 ms after the stop, for 0.5 s.
    sim.run_steps(static_cast<long>(0.01 / kDt));
    double v_max = 0, w_max = 0;
    for (long k = 0; k < static_cast<long>(0.5 / kDt); ++k) {
      sim.step();
      v_max = std::max(v_max, sim.particles().v[0].norm());
      w_max = std::max(w_max, sim.particles().omega[0].norm());
    }
    EXPECT_LT(v_max, 1e-5) << c.name << ": max |v| (m/s) at rest";
    EXPECT_LT(w_max, 1e-5) << c.name << ": max |omega| (rad/s) at rest";
    std::printf("%s: a = %.5f m/s^2 (expected %.5f), stop at %.4f s (%.4f), at rest: max |v| "
                "%.3g m/s, max |omega| %.3g rad/s\n",
                c.name, f.slope, a_expect, t_stop, v0 / 0.350, v_max, w_max);
  }
}

// 2 deg < theta_c = 2.862 deg: released at rest it does not start rolling (mean speed over 1 s
// below 1e-4 m/s; physics.md 8.5 expects a creep of about (5/2) g sin(theta) dt = 8.6e-6 m/s).
TEST(RollingFriction, InclineBelowCriticalAngleStaysAtRest) {
  EXPECT_NEAR(std::atan(kMuROverR) * 180.0 / phys::kPiD, 2.862, 5e-4);
  for (const Case& c : kSizes) {
    Simulation sim(rolling_scene(c.species, 2.0, Vec3::Zero(), 0.05), Comm());
    double sum = 0;
    const long n = static_cast<long>(1.0 / kDt);
    for (long k = 0; k < n; ++k) {
      sim.step();
      sum += sim.particles().v[0].norm();
    }
    EXPECT_LT(sum / static_cast<double>(n), 1e-4) << c.name << ": mean speed (m/s) over 1 s";
    std::printf("%s at 2 deg: mean speed %.3g m/s\n", c.name, sum / static_cast<double>(n));
  }
}

// Above theta_c it rolls at a = (5/7) g (sin th - (mu_r/R') cos th): 0.139, 0.872, 2.067 m/s^2 at
// 4, 10, 20 deg, within 2 %; measured over 0.05-0.3 s after a release from rest.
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
      EXPECT_NEAR(a, ang.a_table, 0.005 * ang.a_table) << "closed form vs physics.md 3(d)";
      const double slope = phys::fit_line(t, v).slope;
      EXPECT_NEAR(slope, a, 0.02 * a) << c.name << " at " << ang.theta << " deg";
      std::printf("%s at %.0f deg: a = %.5f m/s^2 (expected %.5f, %+.2f %%)\n", c.name, ang.theta,
                  slope, a, 100.0 * (slope / a - 1.0));
      // Pure rolling: the contact point does not slip.
      const Particles& p = sim.particles();
      const double rp =
          phys::radius(c.species) -
          0.5 * phys::static_overlap(c.species, phys::mass(c.species) * phys::kG0 *
                                                    std::cos(ang.theta * phys::kPiD / 180.0));
      EXPECT_LT(std::abs(p.v[0].x() - p.omega[0].y() * rp), 1e-3 * std::abs(p.v[0].x()))
          << c.name << " at " << ang.theta << " deg: slip";
    }
  }
}

} // namespace
