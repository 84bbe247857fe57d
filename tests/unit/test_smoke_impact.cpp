// Two equal spheres meeting head-on without damping or friction must rebound with their
// approach speed (Hertz is conservative), and the peak overlap must match Hertz theory.
#include "segdem/simulation.hpp"
#include "test_scenes.hpp"

#include <cstdio>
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
  std::printf("rebound %.9f %.9f (|v| %.3g), peak overlap %.6e (table 46.04e-6)\n", p.v[a].x(),
              p.v[1 - a].x(), v, max_overlap);
  // Measured: rebound speed 3.7e-6 above v (relative), largest sampled overlap 4.60413e-5, 8.5e-6
  // above the closed form 4.604087e-5 (dt = t_c / 135, contact phase 0). Bounds ~1.6x (were
  // 1e-3 and 1 %). The overlap is compared with the table's 46.04 um, so its bound adds the
  // table's rounding (half a unit of the last digit, 0.005 um = 1.1e-4).
  EXPECT_NEAR(p.v[a].x(), -v, 6e-6 * v);
  EXPECT_NEAR(p.v[1 - a].x(), v, 6e-6 * v);
  EXPECT_NEAR(max_overlap, 46.04e-6, 0.005e-6 + 1.4e-5 * 46.04e-6); // physics.md 3(a), S-S 1 m/s
}
