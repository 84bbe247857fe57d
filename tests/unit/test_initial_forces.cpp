// Forces are evaluated once before the first step (Simulation::prime_forces), so particles
// placed overlapping (allow_overlap = true) feel their contacts in the first half-kick. Checked
// against the closed form of one velocity-Verlet step from rest at overlap delta0 (no gravity,
// undamped Hertz, physics.md 1.2):
//   v(1/2) = dt/2 F0/m,  x(1) = x0 + dt v(1/2),  v(1) = v(1/2) + dt/2 F1/m,
// with F0 = K delta0^1.5 and F1 = K delta1^1.5 at the overlap after the drift. Without the
// initial evaluation the first half-kick had gravity only: x(1) = x0 and v(1) = dt/2 F0/m.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr int kWall = -1;

Scene quiet_scene(double dt) {
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
  s.contact.normal = NormalModel::Hertz;
  s.contact.tangential = TangentialModel::Off;
  s.contact.rolling = RollingModel::Off;
  return s;
}

// Two small spheres at rest overlapping by delta0 along x: each is pushed apart.
TEST(InitialForces, OverlappingPairFeelsItsContactInTheFirstHalfKick) {
  const double dt = 1e-6, delta0 = 20e-6, r = phys::radius(0), m = phys::mass(0);
  Scene s = quiet_scene(dt);
  s.particles = {scenes::particle(0, Vec3(-(r - 0.5 * delta0), 0, 0)),
                 scenes::particle(0, Vec3(r - 0.5 * delta0, 0, 0))};
  Simulation sim(s, Comm());
  const double rs = phys::r_star(0, 0);
  const double f0 = phys::hertz_force(rs, delta0);
  const double v_half = 0.5 * dt * f0 / m;
  const double delta1 = delta0 - 2.0 * dt * v_half; // both move apart by dt v(1/2)
  const double f1 = phys::hertz_force(rs, delta1);
  const double v1 = v_half + 0.5 * dt * f1 / m;
  sim.step();
  const Particles& p = sim.particles();
  const std::size_t a = phys::find_id(p, 0), b = phys::find_id(p, 1);
  EXPECT_NEAR(p.x[b].x() - (r - 0.5 * delta0), dt * v_half, 1e-9 * dt * v_half)
      << "the first drift uses v(1/2) = dt/2 F0/m";
  EXPECT_NEAR(p.v[b].x(), v1, 1e-9 * v1);
  EXPECT_NEAR(p.v[a].x(), -v1, 1e-9 * v1);
  EXPECT_EQ(p.v[a].y(), 0.0);
  EXPECT_NEAR(-p.f[a].x(), f1, 1e-9 * f1);
  // One more step: still the closed form of velocity Verlet (no half-step lag carried over).
  const double delta2 = delta1 - 2.0 * dt * (v1 + 0.5 * dt * f1 / m);
  const double v2 = v1 + 0.5 * dt * f1 / m + 0.5 * dt * phys::hertz_force(rs, delta2) / m;
  sim.step();
  EXPECT_NEAR(p.v[phys::find_id(p, 1)].x(), v2, 1e-9 * v2);
}

// A large sphere placed overlapping the floor by delta0, with gravity: the first half-kick
// carries the wall force as well as gravity.
TEST(InitialForces, OverlappingWallContactFeelsItInTheFirstHalfKick) {
  const double dt = 1e-6, delta0 = 30e-6, r = phys::radius(1), m = phys::mass(1), g = 9.81;
  Scene s = quiet_scene(dt);
  s.gravity = Vec3(0, 0, -g);
  s.walls = {scenes::floor_wall(0.0)};
  s.particles = {scenes::particle(1, Vec3(0, 0, r - delta0))};
  Simulation sim(s, Comm());
  const double rs = phys::r_star(1, kWall);
  const double f0 = phys::hertz_force(rs, delta0);
  const double v_half = 0.5 * dt * (f0 / m - g);
  const double delta1 = delta0 - dt * v_half;
  const double v1 = v_half + 0.5 * dt * (phys::hertz_force(rs, delta1) / m - g);
  ASSERT_GT(f0, 10.0 * m * g);
  sim.step();
  const Particles& p = sim.particles();
  EXPECT_NEAR(p.x[0].z() - (r - delta0), dt * v_half, 1e-9 * dt * v_half);
  EXPECT_NEAR(p.v[0].z(), v1, 1e-9 * v1);
}

// Particles that touch nothing: the initial pass gives gravity alone, bit for bit what the
// first half-kick used before (m g), so free flight is unchanged.
TEST(InitialForces, FreeParticleUnchanged) {
  const double dt = 1e-5, m = phys::mass(0);
  Scene s = quiet_scene(dt);
  s.gravity = Vec3(0, 0, -9.81);
  s.particles = {scenes::particle(0, Vec3(0, 0, 0.01), Vec3(0.1, 0, 0))};
  Simulation sim(s, Comm());
  sim.prime_forces();
  EXPECT_TRUE(phys::same_bits(sim.particles().f[0], m * s.gravity));
  sim.step();
  const Vec3 v =
      Vec3(0.1, 0, 0) + (0.5 * dt / m) * (m * s.gravity) + (0.5 * dt / m) * (m * s.gravity);
  EXPECT_TRUE(phys::same_bits(sim.particles().v[0], v));
}

} // namespace
