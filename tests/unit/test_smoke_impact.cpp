// Two equal spheres meeting head-on without damping or friction must rebound with their
// approach speed (Hertz is conservative), and the peak overlap must match Hertz theory.
#include "segdem/simulation.hpp"
#include "test_scenes.hpp"

#include <gtest/gtest.h>

using namespace segdem;

TEST(SmokeImpact, UndampedHeadOnRebound) {
  Scene s = scenes::paper_scene(1e-6, 1e-3);
  s.contact.normal = NormalModel::Hertz;
  s.contact.tangential = TangentialModel::Off;
  s.contact.rolling = RollingModel::Off;
  const double v = 0.5; // each, so v_rel = 1 m/s
  s.particles = {scenes::particle(0, Vec3(-0.00105, 0, 0), Vec3(v, 0, 0)),
                 scenes::particle(0, Vec3(0.00105, 0, 0), Vec3(-v, 0, 0))};
  Simulation sim(s, Comm());
  double max_overlap = 0;
  for (int k = 0; k < 1000; ++k) {
    sim.step();
    const auto& p = sim.particles();
    max_overlap = std::max(max_overlap, 0.002 - (p.x[1] - p.x[0]).norm());
  }
  const auto& p = sim.particles();
  const int a = p.id[0] == 0 ? 0 : 1;
  EXPECT_NEAR(p.v[a].x(), -v, 1e-3 * v);
  EXPECT_NEAR(p.v[1 - a].x(), v, 1e-3 * v);
  EXPECT_NEAR(max_overlap, 46.04e-6, 0.01 * 46.04e-6); // physics.md 3(a), S-S at 1 m/s
}
