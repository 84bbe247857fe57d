// Hard case H3 (issue #11): a dt ladder up to the guard (dt <= 0.5 t_R, the deck's limit). A
// sphere bounces on the floor under gravity, ten times. In flight the step conserves
// E = m v^2 / 2 + m g (z - r) exactly (a constant force; z - r is the height of the sphere's
// bottom above the floor, so E is the bounce's own energy), so E measured in each flight
// compares the bounces: with the undamped law it stays within a bound at every rung, with the
// damped law it falls at every bounce. Past the guard the ladder goes on until the undamped
// bounce gains energy (5 % over the ten bounces) or the state is no longer finite: that first
// unstable fraction is printed, and it must lie above the guard.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>
#include <vector>

using namespace segdem;

namespace {

double rayleigh_time(int species) {
  const double g = phys::kE / (2 * (1 + phys::kNu));
  return std::numbers::pi * phys::radius(species) * std::sqrt(phys::kRho / g) /
         (0.1631 * phys::kNu + 0.8766);
}

struct Bounces {
  std::vector<double> flight_energy; // E in each flight, the drop first
  bool finite = true;
};

// Drops species `sp` from 3 mm above the floor and follows `n` bounces at dt = fraction t_R.
Bounces bounce(int sp, double fraction, bool damped, int n) {
  const double dt = fraction * rayleigh_time(sp);
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.005), Vec3(0.02, 0.02, 0.02));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.contact.normal = damped ? NormalModel::HertzDamped : NormalModel::Hertz;
  s.contact.tangential = TangentialModel::Off;
  s.contact.rolling = RollingModel::Off;
  s.time.allow_large_dt = true;
  s.walls = {scenes::floor_wall(0.0)};
  const double r = phys::radius(sp), m = phys::mass(sp);
  s.particles = {scenes::particle(sp, Vec3(0, 0, r + 0.003))};
  Simulation sim(s, Comm());
  Bounces b;
  const auto energy = [&](const Particles& p) {
    return 0.5 * m * p.v[0].squaredNorm() + m * phys::kG0 * (p.x[0].z() - r);
  };
  b.flight_energy.push_back(energy(sim.particles()));
  bool in_contact = false;
  const double period = 2 * std::sqrt(2 * 0.003 / phys::kG0);
  const auto max_steps = static_cast<std::int64_t>((n + 1) * period / dt);
  for (std::int64_t k = 0; k < max_steps && static_cast<int>(b.flight_energy.size()) <= n; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    if (!p.x[0].allFinite() || !p.v[0].allFinite() || p.x[0].z() < 0) {
      b.finite = false;
      return b;
    }
    const bool touching = p.contacts[0] > 0;
    if (in_contact && !touching) b.flight_energy.push_back(energy(p)); // just left the floor
    in_contact = touching;
  }
  return b;
}

// The largest |E_k / E_0 - 1| over the flights.
double drift(const Bounces& b) {
  double d = 0;
  for (double e : b.flight_energy) d = std::max(d, std::abs(e / b.flight_energy[0] - 1));
  return d;
}

} // namespace

TEST(StabilityH3, DtLadderUpToTheGuardKeepsBouncesBoundedAndDecaying) {
  constexpr int kBounces = 10;
  constexpr double kBound = 3e-2;     // the most measured, 2.3e-2 at 0.5 t_R, and a margin
  constexpr double kFineBound = 2e-3; // up to 0.1 t_R (measured 8.2e-4)
  for (int sp : {0, 1}) {
    double worst = 0;
    for (double f : {0.05, 0.1, 0.2, 0.3, 0.43, 0.5}) {
      const Bounces free = bounce(sp, f, false, kBounces);
      ASSERT_TRUE(free.finite) << "species " << sp << ", dt = " << f << " t_R";
      ASSERT_EQ(free.flight_energy.size(), static_cast<std::size_t>(kBounces + 1))
          << "species " << sp << ", dt = " << f << " t_R: the sphere should keep bouncing";
      worst = std::max(worst, drift(free));
      std::printf("H3 species %d, dt = %.2f t_R: undamped energy drift %.2e\n", sp, f, drift(free));
      EXPECT_LT(drift(free), f <= 0.1 ? kFineBound : kBound)
          << "species " << sp << ", dt = " << f << " t_R";
      const Bounces damped = bounce(sp, f, true, kBounces);
      ASSERT_TRUE(damped.finite);
      ASSERT_GE(damped.flight_energy.size(), 4u) << "species " << sp << ", dt = " << f;
      for (std::size_t k = 1; k < damped.flight_energy.size(); ++k)
        EXPECT_LT(damped.flight_energy[k], damped.flight_energy[k - 1])
            << "species " << sp << ", dt = " << f << " t_R, bounce " << k;
    }
    double first_unstable = 0;
    for (double f : {0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0}) {
      const Bounces free = bounce(sp, f, false, kBounces);
      const double gain = free.finite && free.flight_energy.size() > 1
                              ? free.flight_energy.back() / free.flight_energy[0] - 1
                              : 1.0;
      if (!free.finite || gain > 0.05) {
        first_unstable = f;
        break;
      }
    }
    std::printf("H3 species %d: undamped energy drift over %d bounces up to dt = 0.5 t_R: %.2e "
                "(bound 3e-2); first unstable dt: %.1f t_R%s\n",
                sp, kBounces, worst, first_unstable > 0 ? first_unstable : 3.0,
                first_unstable > 0 ? "" : " or more (stable to the end of the ladder)");
    ASSERT_GT(first_unstable, 0) << "the ladder should find where the undamped bounce fails";
    EXPECT_GT(first_unstable, 0.5) << "species " << sp << ": unstable below the guard";
  }
}
