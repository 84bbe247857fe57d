// The impact probe behind `segdem check`'s per-contact accuracy and tools/accuracy-cost's Table A
// (app/impact_probe.hpp), against closed forms computed here from physics.md: the undamped Hertz
// impact (e = 1, t_c and delta_max of section 2), the damped, clamped restitution of section 1.3
// (an RK4 integration of the scale-free equation), and the first-order convergence of the
// damped law's restitution in dt (physics.md 8.3). Also the wall lever arm option
// (contact.wall_arm): the torque on a sliding sphere is arm x friction, with arm R - delta or
// R - delta/2 as chosen.
#include "physics_helpers.hpp"
#include "segdem/app/impact_probe.hpp"
#include "segdem/simulation.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace segdem;

namespace {

Scene undamped() {
  Scene s = scenes::paper_scene(1e-6);
  s.contact.normal = NormalModel::Hertz;
  s.contact.tangential = TangentialModel::Off;
  s.contact.rolling = RollingModel::Off;
  return s;
}

TEST(ImpactProbe, UndampedHertzMatchesTheClosedForm) {
  const double v = 1.0;
  for (int a : {0, 1})
    for (int b : {a, kImpactWall}) {
      const double ms = phys::m_star(a, b), rs = phys::r_star(a, b);
      const double tc = phys::hertz_contact_time(ms, rs, v);
      const ImpactMeasure m = measure_impact(undamped(), {a, b, v, 0.0, tc / 400, 0.3});
      ASSERT_TRUE(m.separated);
      // Achieved at t_c/400: 1.9e-7, 4.8e-6, 2.7e-6, 3.7e-7 (velocity Verlet's O(dt^2)).
      EXPECT_NEAR(m.restitution, 1.0, 3e-7) << a << " on " << b;
      EXPECT_NEAR(m.contact_time / tc, 1.0, 7e-6) << a << " on " << b;
      EXPECT_NEAR(m.peak_overlap / phys::hertz_delta_max(ms, rs, v), 1.0, 4e-6) << a << " on " << b;
      EXPECT_NEAR(m.energy_loss, 0.0, 6e-7) << a << " on " << b;
    }
}

TEST(ImpactProbe, DampedClampedRestitutionIsPhysicsOneThree) {
  const Scene s = scenes::paper_scene(1e-6); // the default law: Table 1 with the clamp
  const double e = phys::scaled_impact(0.3, 8, true).e;
  for (int b : {0, 1, kImpactWall}) {
    const double tc = phys::hertz_contact_time(phys::m_star(0, b), phys::r_star(0, b), 1.5);
    const ImpactMeasure m = measure_impact(s, {0, b, 1.5, 0.0, tc / 2000, 0.0});
    // Achieved at t_c/2000: 3.4e-5 (the first-order bias of the damping).
    EXPECT_NEAR(m.restitution, e, 5e-5) << "small on " << b;
  }
}

// Halving dt halves the restitution bias of the damped law (first order, physics.md 8.3), and
// the bias is low: coarse steps give too low a rebound and too short a contact.
TEST(ImpactProbe, DampedBiasIsFirstOrderInDt) {
  Scene s = scenes::paper_scene(1e-6);
  const double t_r = MaterialTable(s).min_rayleigh_time();
  ErrorOptions o;
  o.speed = 1.5;
  EXPECT_EQ(contact_errors(s, 0.1 * t_r, o).size(), 3u) << "no wall, no wall contact";
  s.walls = {scenes::floor_wall(-0.05)};
  const std::vector<ContactError> coarse = contact_errors(s, 0.1 * t_r, o);
  const std::vector<ContactError> fine = contact_errors(s, 0.05 * t_r, o);
  ASSERT_EQ(coarse.size(), 5u); // 3 pairs, 2 walls
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    EXPECT_LT(coarse[k].e_mean, 0.0) << coarse[k].label;
    EXPECT_LT(coarse[k].tc_mean, 0.0) << coarse[k].label;
    const double order = std::log2(coarse[k].e_mean / fine[k].e_mean);
    EXPECT_NEAR(order, 1.0, 0.25) << coarse[k].label;
    EXPECT_LE(std::abs(coarse[k].e_mean), std::abs(coarse[k].e_worst)) << coarse[k].label;
  }
}

TEST(ImpactProbe, RefusesABadSetup) {
  const Scene s = scenes::paper_scene(1e-6);
  EXPECT_THROW(measure_impact(s, {2, kImpactWall, 1.0, 0.0, 1e-6, 0.0}), std::invalid_argument);
  EXPECT_THROW(measure_impact(s, {0, 0, 1.0, 0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(measure_impact(s, {0, 0, 1.0, 0.0, 1e-6, 1.0}), std::invalid_argument);
}

// A sphere sliding on a floor without rolling friction: the torque is r x F_t with the contact
// point `arm` below the centre, so torque_y = -arm f_x.
double measured_arm(WallMaterial material, WallArm arm) {
  Scene s = phys::box_scene(1e-6, Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.05));
  s.gravity = Vec3(0, 0, -9.81);
  s.contact.rolling = RollingModel::Off;
  s.contact.wall_material = material;
  s.contact.wall_arm = arm;
  s.walls = {scenes::floor_wall(0.0)};
  const double r = phys::radius(1);
  s.particles = {scenes::particle(1, Vec3(0, 0, r - 2e-5), Vec3(0.5, 0, 0))};
  Simulation sim(s, Comm());
  sim.run_steps(3);
  const Particles& p = sim.particles();
  EXPECT_GT(std::abs(p.f[0].x()), 0.0);
  return -p.torque[0].y() / p.f[0].x();
}

TEST(WallArm, TorqueArmFollowsTheChoice) {
  const double r = phys::radius(1);
  for (WallMaterial m : {WallMaterial::SameAsParticles, WallMaterial::Rigid})
    for (WallArm a : {WallArm::Material, WallArm::RMinusDelta, WallArm::RMinusHalfDelta}) {
      ContactSpec c;
      c.wall_material = m;
      c.wall_arm = a;
      const bool full =
          a == WallArm::RMinusDelta || (a == WallArm::Material && m == WallMaterial::Rigid);
      EXPECT_EQ(wall_arm_is_full_overlap(c), full);
      const double arm = measured_arm(m, a);
      const double delta = r - arm; // R - arm is delta or delta/2
      EXPECT_GT(delta, 0.0);
      // The overlap is about 2e-5 m: the arm is R - 2e-5 (full) or R - 1e-5 (half).
      EXPECT_NEAR(delta, full ? 2e-5 : 1e-5, 2e-6) << static_cast<int>(m) << static_cast<int>(a);
    }
}

} // namespace
