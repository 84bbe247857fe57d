// Hard cases that must stay stable (issue #11, H1 and H2), with the default contact law:
//  H1  no energy is created in an oblique impact at any angle 0-89 degrees, for every pair type
//      and the wall, at 0.5-6 m/s, with and without spin, for dt up to half the Rayleigh time;
//  H2  5-10 m/s impacts on a plane: the state stays finite, the sphere never ends behind the
//      plane, and with dt = t_c / 20 the peak overlap is within 5 % of the Hertz closed form
//      (undamped normal law, physics.md 3(a)).
// Each test prints the bound it measured (the worst case), so the closing figures come from here.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>

using namespace segdem;

namespace {

constexpr int kWall = -1;

// Rayleigh time of a species (physics.md 2): pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
double rayleigh_time(int species) {
  const double g = phys::kE / (2 * (1 + phys::kNu));
  return std::numbers::pi * phys::radius(species) * std::sqrt(phys::kRho / g) /
         (0.1631 * phys::kNu + 0.8766);
}

double kinetic_energy(const Particles& p) {
  double e = 0;
  for (std::size_t k = 0; k < p.n_owned; ++k)
    e += 0.5 * p.mass[k] * p.v[k].squaredNorm() + 0.5 * p.inertia[k] * p.omega[k].squaredNorm();
  return e;
}

struct Impact {
  int a, b; // species; b = kWall for the floor
  double angle_deg, speed, dt;
  bool spin;
};

// Energy after the bodies have separated over the energy before, and whether the state stayed
// finite; the sphere approaches at `angle` from the normal, optionally spinning.
struct Outcome {
  double energy_ratio = 0;
  bool finite = true, touched = false, separated = false;
  std::int64_t steps = 0;
};

Outcome run(const Impact& c) {
  Scene s = phys::box_scene(c.dt, Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05));
  const double th = c.angle_deg * std::numbers::pi / 180;
  const double ra = phys::radius(c.a);
  const Vec3 w = c.spin ? Vec3(0, c.speed / ra, 0.3 * c.speed / ra) : Vec3::Zero();
  const double gap =
      2.5 * c.speed * c.dt; // a couple of steps of approach: the contact phase varies
  if (c.b == kWall) {
    s.walls = {scenes::floor_wall(0.0)};
    s.particles = {scenes::particle(c.a, Vec3(0, 0, ra + gap * std::cos(th) + 1e-9),
                                    c.speed * Vec3(std::sin(th), 0, -std::cos(th)), w)};
  } else {
    const double rb = phys::radius(c.b);
    // Particle a moves at `speed` toward b, offset sideways so that the normal at contact makes
    // `angle` with the relative velocity.
    const double reach = ra + rb;
    const Vec3 at_contact(-reach * std::cos(th), reach * std::sin(th), 0);
    const Vec3 v(c.speed, 0, 0);
    s.particles = {scenes::particle(c.a, at_contact - (gap + 1e-9) * Vec3::UnitX(), v, w),
                   scenes::particle(c.b, Vec3::Zero(), Vec3::Zero(), -w)};
  }
  Simulation sim(s, Comm());
  const double e0 = kinetic_energy(sim.particles());
  Outcome o;
  const double t_limit = 40 * rayleigh_time(c.a) + 20 * c.dt;
  const std::int64_t max_steps = static_cast<std::int64_t>(t_limit / c.dt) + 50;
  bool touched = false;
  // A pair that has not touched once a gap plus two diameters have gone by never will.
  const double pass = gap + 2 * (ra + (c.b == kWall ? ra : phys::radius(c.b))) + 1e-4;
  for (std::int64_t k = 0; k < max_steps; ++k) {
    if (!touched && c.b != kWall && static_cast<double>(k) * c.dt * c.speed > pass) break;
    sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.n_owned; ++i)
      if (!p.x[i].allFinite() || !p.v[i].allFinite() || !p.omega[i].allFinite()) o.finite = false;
    if (!o.finite) return o;
    int contacts = 0;
    for (std::size_t i = 0; i < p.n_owned; ++i) contacts += p.contacts[i];
    if (contacts > 0) touched = o.touched = true;
    if (touched && contacts == 0) {
      o.separated = true;
      break;
    }
  }
  o.energy_ratio = kinetic_energy(sim.particles()) / e0;
  o.steps = sim.step_index();
  return o;
}

} // namespace

TEST(StabilityH1, ObliqueImpactsNeverCreateEnergy) {
  const int pairs[][2] = {{0, 0}, {0, 1}, {1, 1}, {0, kWall}, {1, kWall}};
  const double angles[] = {0, 10, 30, 45, 60, 75, 85, 89};
  const double speeds[] = {0.5, 2.0, 6.0};
  const double dt_fractions[] = {0.05, 0.2, 0.43, 0.5}; // of the smaller Rayleigh time involved
  double worst = 0;
  int cases = 0, missed = 0;
  for (const auto& pr : pairs)
    for (double angle : angles)
      for (double v : speeds)
        for (double f : dt_fractions)
          for (bool spin : {false, true}) {
            const int smaller = pr[1] == kWall ? pr[0] : std::min(pr[0], pr[1]);
            const Impact c{pr[0], pr[1], angle, v, f * rayleigh_time(smaller), spin};
            const Outcome o = run(c);
            ++cases;
            ASSERT_TRUE(o.finite) << "pair " << pr[0] << "/" << pr[1] << " at " << angle << " deg, "
                                  << v << " m/s, dt " << f << " t_R";
            // A grazing pass at 85-89 degrees can fall between two steps (the overlap lasts
            // less than one step): no contact, nothing to check. At smaller angles it must touch.
            if (!o.touched) {
              EXPECT_GE(angle, 85) << "no contact at " << angle << " deg";
              ++missed;
              continue;
            }
            ASSERT_TRUE(o.separated) << "the bodies did not separate: " << pr[0] << "/" << pr[1]
                                     << " at " << angle << " deg, " << v << " m/s";
            worst = std::max(worst, o.energy_ratio);
            EXPECT_LE(o.energy_ratio, 1.0)
                << "energy created: pair " << pr[0] << "/" << pr[1] << " at " << angle << " deg, "
                << v << " m/s, dt " << f << " t_R, spin " << spin;
          }
  std::printf("H1: %d impacts (%d grazing passes between two steps); the largest kinetic energy "
              "after / before is %.6f\n",
              cases, missed, worst);
}

TEST(StabilityH2, FastWallImpactsStayFiniteAndHitTheClosedForm) {
  double worst_overlap_error = 0;
  for (int sp : {0, 1})
    for (double v : {5.0, 7.5, 10.0}) {
      // Undamped normal law, no friction: the closed form of physics.md 3(a) holds.
      const double ra = phys::radius(sp);
      const double delta_max = phys::hertz_delta_max(phys::mass(sp), ra, v);
      const double t_c = phys::hertz_contact_time(phys::mass(sp), ra, v);
      for (double dt : {t_c / 20, 2.25e-5}) { // resolved, and the paper's step
        Scene s = phys::box_scene(dt, Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05));
        s.contact.normal = NormalModel::Hertz;
        s.contact.tangential = TangentialModel::Off;
        s.contact.rolling = RollingModel::Off;
        s.time.allow_large_dt = true;
        s.walls = {scenes::floor_wall(0.0)};
        s.particles = {scenes::particle(sp, Vec3(0, 0, ra + 0.37 * v * dt), Vec3(0, 0, -v))};
        Simulation sim(s, Comm());
        double peak = 0;
        bool behind = false;
        for (int k = 0; k < static_cast<int>(4 * t_c / dt) + 10; ++k) {
          sim.step();
          const Particles& p = sim.particles();
          ASSERT_TRUE(p.x[0].allFinite() && p.v[0].allFinite()) << sp << " at " << v << " m/s";
          peak = std::max(peak, ra - p.x[0].z());
          if (p.x[0].z() < 0) behind = true;
        }
        const Particles& p = sim.particles();
        EXPECT_FALSE(behind) << "the centre went behind the plane: " << sp << ", " << v << " m/s";
        EXPECT_GT(p.v[0].z(), 0) << "no rebound: " << sp << ", " << v << " m/s, dt " << dt;
        if (dt < 2.25e-5) {
          const double err = std::abs(peak - delta_max) / delta_max;
          worst_overlap_error = std::max(worst_overlap_error, err);
          EXPECT_LT(err, 0.05) << sp << " at " << v << " m/s: peak " << peak << " vs " << delta_max;
        }
      }
    }
  std::printf("H2: worst peak-overlap error at dt = t_c/20: %.4f (limit 0.05)\n",
              worst_overlap_error);
}
