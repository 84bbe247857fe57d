// Hard cases at rest (issue #11): H5 a static column and a pyramid held by side walls carry their
// weight exactly (net force on every sphere below 1e-6 of its weight once settled) and do not
// creep; H6 a spinning sphere nested on three others (four contacts, the rolling cap shared by
// N_roll = 4) stops and stays stopped.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>

using namespace segdem;

namespace {

Scene resting_scene() {
  Scene s = phys::box_scene(2e-6, Vec3(-0.03, -0.03, -0.005), Vec3(0.03, 0.03, 0.06));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.walls = {scenes::floor_wall(0.0)};
  s.time.duration = 1.0;
  return s;
}

// Largest |net force| / weight over the particles, and the largest displacement over `steps`.
struct Rest {
  double force_ratio = 0, creep = 0, spin = 0;
};

Rest settle_and_watch(Simulation& sim, std::int64_t settle_steps, std::int64_t watch_steps) {
  sim.run_steps(settle_steps);
  std::vector<Vec3> x0(sim.particles().x.begin(),
                       sim.particles().x.begin() + sim.particles().n_owned);
  Rest r;
  for (std::int64_t k = 0; k < watch_steps; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.n_owned; ++i) {
      // p.f is the net force: contacts, walls and gravity.
      r.force_ratio = std::max(r.force_ratio, p.f[i].norm() / (p.mass[i] * phys::kG0));
      r.spin = std::max(r.spin, p.omega[i].norm());
    }
  }
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.n_owned; ++i) r.creep = std::max(r.creep, (p.x[i] - x0[i]).norm());
  return r;
}

// H5's bound: the net force below 1e-6 of the weight, no creep above 1 nm over the watch.
void expect_carried(const char* what, const Rest& rest) {
  std::printf("%s: net force / weight %.2e, creep %.2e m over 20 ms\n", what, rest.force_ratio,
              rest.creep);
  EXPECT_LT(rest.force_ratio, 1e-6) << what;
  EXPECT_LT(rest.creep, 1e-9) << what;
}

} // namespace

TEST(StabilityH5, StaticColumnCarriesItsWeightWithoutCreep) {
  Scene s = resting_scene();
  const double r = phys::radius(0);
  for (int k = 0; k < 6; ++k) // a hair apart: the column settles under its own weight
    s.particles.push_back(scenes::particle(0, Vec3(0, 0, r + k * (2 * r + 1e-7) + 1e-7)));
  Simulation sim(s, Comm());
  const Rest rest = settle_and_watch(sim, 150000, 10000); // 300 ms settling, 20 ms watched
  expect_carried("H5 column", rest);
}

TEST(StabilityH5, PyramidBetweenWallsCarriesItsWeightWithoutCreep) {
  Scene s = resting_scene();
  const double r = phys::radius(1);
  PlaneWall left, right;
  left.point = Vec3(-2 * r, 0, 0);
  left.normal = Vec3(1, 0, 0);
  right.point = Vec3(2 * r, 0, 0);
  right.normal = Vec3(-1, 0, 0);
  s.walls.push_back({"left", left});
  s.walls.push_back({"right", right});
  // Two large spheres side by side on the floor between the walls, a third on top of them.
  s.particles = {scenes::particle(1, Vec3(-r, 0, r + 1e-7)),
                 scenes::particle(1, Vec3(r, 0, r + 1e-7)),
                 scenes::particle(1, Vec3(0, 0, r + std::sqrt(3.0) * r + 1e-6))};
  Simulation sim(s, Comm());
  const Rest rest = settle_and_watch(sim, 25000, 10000);
  expect_carried("H5 pyramid", rest);
}

TEST(StabilityH6, SpinningSphereOnThreeStopsAndStaysStopped) {
  Scene s = resting_scene();
  const double R = phys::radius(1), r = phys::radius(0);
  // Three large spheres in a touching triangle on the floor, a small one nested on top,
  // spinning about a horizontal axis: four contacts each for the rolling cap.
  const double c = 2 * R / std::sqrt(3.0); // circumradius of the triangle
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * std::numbers::pi * k / 3;
    s.particles.push_back(scenes::particle(1, Vec3(c * std::cos(a), c * std::sin(a), R + 1e-7)));
  }
  const double h = std::sqrt((R + r) * (R + r) - c * c); // height above the large centres
  s.particles.push_back(
      scenes::particle(0, Vec3(0, 0, R + h + 1e-6), Vec3::Zero(), Vec3(60.0, 0, 0)));
  // Side walls keep the base from spreading (a bed would).
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * std::numbers::pi * k / 3;
    PlaneWall w;
    w.normal = -Vec3(std::cos(a), std::sin(a), 0);
    w.point = (c + R) * Vec3(std::cos(a), std::sin(a), 0);
    s.walls.push_back({"side" + std::to_string(k), w});
  }
  Simulation sim(s, Comm());
  const Rest rest = settle_and_watch(sim, 50000, 10000); // 100 ms to stop, 20 ms watched
  std::printf("H6: largest spin after 100 ms %.2e rad/s, creep %.2e m over 20 ms\n", rest.spin,
              rest.creep);
  EXPECT_LT(rest.spin, 1e-3);
  EXPECT_LT(rest.creep, 1e-9);
}
