// Hard cases of the contact history (issue #11), with the default contact law:
//  H4  a small grain caged under load. A 2 mm sphere sits on the floor of a flat-bottomed hopper,
//      wedged between two 5 mm spheres that lean on the side walls (60 and 50 degrees from the
//      horizontal: the two push the grain unequally, so its floor contact carries a tangential
//      load and it is spun); a third 5 mm sphere falls 1 mm onto the two. Front and back walls
//      keep the large ones in their plane. No tangential chatter, measured two ways over windows
//      of 5 ms: the slip envelope, the largest tangential slip speed |u_t| at the grain's three
//      contacts, and the zigzag, the largest |w(k+1) - 2 w(k) + w(k-1)| / 4 of the grain's spin
//      w (the amplitude of a two-step oscillation; motion the step resolves contributes only
//      (omega dt)^2 / 4 of its amplitude). Both, and the grain's spin, must fall through the last
//      10 ms (no growing or sustained oscillation) and end below measured bounds, the envelope as
//      a fraction of its peak at the impact. And the whole cage is at rest by 50 ms: the kinetic
//      energy and every |v| and R |w| of the last 5 ms below measured bounds.
//  H9  normal-load cycling with a tangential preload. A 2 mm sphere is pinched between two
//      vertical walls; its weight, held by friction, is the tangential preload in both contacts'
//      history. After 5 ms it is kicked sideways (a velocity set through restore(), the
//      checkpoint path, which keeps the history) so that each wall's normal load cycles between
//      about 1-3 % and 2.6-2.7 times its mean and the unloading contact slides. With the undamped
//      normal law (Hertz) one kick gives ~80 cycles to 50 ms, each contact sliding once per
//      cycle (the sphere ratchets down); the paper's damped law is kicked again every 5 ms,
//      alternating, as its cycles die out. The audited energy, kinetic + gravity + Hertz + the
//      Mindlin spring's (physics.md 1.4, at the current F_cn), must never rise above its value at
//      the start or just after the latest kick beyond a bound set by the step's energy error; and
//      |delta_t| must never exceed delta_t,max = mu (2 - nu) / (2 (1 - nu)) delta_n, with delta_n
//      from the positions: both from physics.md, not from the engine's MaterialTable. The history
//      is read with Simulation::history() (the checkpoints' records).
// Both run at the paper's step, 2.25e-5 s (the production decks' dt; 0.43 t_R of the grain), and
// at the recommended 5e-6 s. Each test prints what it measured; the bounds sit a modest margin
// above the larger of the two steps' figures, except where a note at the assertion gives the
// reason for another (H9 measures 0 for some).
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>
#include <vector>

using namespace segdem;

namespace {

constexpr double kPaperDt = 2.25e-5;
constexpr double kFineDt = 5e-6;

double kinetic_energy(const Particles& p) {
  double e = 0;
  for (std::size_t k = 0; k < p.n_owned; ++k)
    e += 0.5 * p.mass[k] * p.v[k].squaredNorm() + 0.5 * p.inertia[k] * p.omega[k].squaredNorm();
  return e;
}

// Tangential slip speed of particle i against particle j (physics.md 1.1: arms R - delta / 2),
// or 0 when they do not touch.
double pair_slip(const Particles& p, std::size_t i, std::size_t j) {
  const Vec3 d = p.x[j] - p.x[i];
  const double dist = d.norm();
  const double delta = p.radius[i] + p.radius[j] - dist;
  if (delta <= 0) return 0;
  const Vec3 n = d / dist;
  const Vec3 u =
      p.v[i] - p.v[j] +
      ((p.radius[i] - 0.5 * delta) * p.omega[i] + (p.radius[j] - 0.5 * delta) * p.omega[j])
          .cross(n);
  return (u - u.dot(n) * n).norm();
}

// The same against a plane wall of the particles' material (arm R - delta / 2, physics.md 1.6
// as the engine chose it).
double wall_slip(const Particles& p, std::size_t i, const PlaneWall& w) {
  const double delta = p.radius[i] - (p.x[i] - w.point).dot(w.normal);
  if (delta <= 0) return 0;
  const Vec3 n = -w.normal; // from the centre towards the wall
  const Vec3 u = p.v[i] + ((p.radius[i] - 0.5 * delta) * p.omega[i]).cross(n);
  return (u - u.dot(n) * n).norm();
}

PlaneWall plane(const Vec3& point, const Vec3& normal) {
  PlaneWall w;
  w.point = point;
  w.normal = normal.normalized();
  return w;
}

// --- H4 ------------------------------------------------------------------------------------

constexpr double kCageTime = 0.05, kCageWindow = 0.005;

struct Cage {
  std::vector<double> envelope; // slip envelope per window, m/s
  std::vector<double> spin;     // the grain's largest |w| per window, rad/s
  std::vector<double> zigzag;   // the grain's two-step oscillation amplitude per window, rad/s
  double kinetic_last = 0;      // the largest kinetic energy of the last window, J
  double kinetic_peak = 0;      // over the run, J
  double speed_last = 0;        // the largest |v| or R |w| of the last window, m/s
  int grain_contacts = 0;       // at the end
  bool finite = true;
};

Cage run_cage(double dt) {
  Scene s = phys::box_scene(dt, Vec3(-0.012, -0.006, -0.002), Vec3(0.012, 0.006, 0.016));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.time.allow_large_dt = true; // the paper's step is above the deck's guard for 2 mm spheres
  const double r = phys::radius(0), R = phys::radius(1), gap = 1e-7;
  const double deg = std::numbers::pi / 180;
  // The large ones touch the grain along lines 30 degrees above the horizontal, the same on
  // both sides...
  const Vec3 grain(0, 0, r + gap);
  const Vec3 left = grain + (r + R + gap) * Vec3(-std::cos(30 * deg), 0, std::sin(30 * deg));
  const Vec3 right = grain + (r + R + gap) * Vec3(std::cos(30 * deg), 0, std::sin(30 * deg));
  // ... and lean on side walls at 60 (left) and 50 degrees (right) from the horizontal. Without
  // friction each would rest there on its wall and the grain, pushing the grain with 1.0 and
  // 0.81 times its own weight (before the top sphere's share): the grain's floor friction takes
  // the difference.
  const Vec3 n_left(std::sin(60 * deg), 0, std::cos(60 * deg));
  const Vec3 n_right(-std::sin(50 * deg), 0, std::cos(50 * deg));
  // The third large sphere falls 1 mm onto the two (0.14 m/s at impact).
  const double top_z = left.z() + std::sqrt(4 * R * R - left.x() * left.x());
  const Vec3 top(0, 0, top_z + 1e-3);
  s.walls = {scenes::floor_wall(0.0),
             {"left", plane(left - (R + gap) * n_left, n_left)},
             {"right", plane(right - (R + gap) * n_right, n_right)},
             {"back", plane(Vec3(0, -(R + gap), 0), Vec3::UnitY())},
             {"front", plane(Vec3(0, R + gap, 0), -Vec3::UnitY())}};
  s.particles = {scenes::particle(0, grain), scenes::particle(1, left), scenes::particle(1, right),
                 scenes::particle(1, top)};
  const PlaneWall floor = std::get<PlaneWall>(s.walls[0].shape);
  Simulation sim(s, Comm());
  Cage c;
  const auto steps = static_cast<std::int64_t>(std::llround(kCageTime / dt));
  const auto per_window = static_cast<std::int64_t>(std::llround(kCageWindow / dt));
  double slip_max = 0, spin_max = 0, zigzag_max = 0;
  Vec3 w1 = Vec3::Zero(), w2 = Vec3::Zero(); // the grain's spin one and two steps back
  for (std::int64_t k = 1; k <= steps; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.n_owned; ++i)
      if (!p.x[i].allFinite() || !p.v[i].allFinite() || !p.omega[i].allFinite()) c.finite = false;
    if (!c.finite) return c;
    const std::size_t g = phys::find_id(p, 0);
    const Vec3& w = p.omega[g];
    slip_max = std::max({slip_max, pair_slip(p, g, phys::find_id(p, 1)),
                         pair_slip(p, g, phys::find_id(p, 2)), wall_slip(p, g, floor)});
    spin_max = std::max(spin_max, w.norm());
    if (k >= 3) zigzag_max = std::max(zigzag_max, 0.25 * (w - 2 * w1 + w2).norm());
    w2 = w1;
    w1 = w;
    const double ke = kinetic_energy(p);
    c.kinetic_peak = std::max(c.kinetic_peak, ke);
    if (k > steps - per_window) {
      c.kinetic_last = std::max(c.kinetic_last, ke);
      for (std::size_t i = 0; i < p.n_owned; ++i)
        c.speed_last = std::max({c.speed_last, p.v[i].norm(), p.radius[i] * p.omega[i].norm()});
    }
    if (k % per_window == 0) {
      c.envelope.push_back(slip_max);
      c.spin.push_back(spin_max);
      c.zigzag.push_back(zigzag_max);
      slip_max = spin_max = zigzag_max = 0;
    }
  }
  c.grain_contacts = sim.particles().contacts[phys::find_id(sim.particles(), 0)];
  return c;
}

void print_windows(const char* what, double dt, const std::vector<double>& v) {
  std::printf("H4 dt %.2e: %s per 5 ms:", dt, what);
  for (double e : v) std::printf(" %.2e", e);
  std::printf("\n");
}

// Each of the last two windows below the one before: the quantity falls through the last 10 ms.
void expect_falling(const std::vector<double>& v, const char* what, double dt) {
  ASSERT_GE(v.size(), 3u);
  for (std::size_t k = v.size() - 2; k < v.size(); ++k)
    EXPECT_LT(v[k], v[k - 1]) << what << " rises or stalls in window " << k << ", dt " << dt;
}

// --- H9 ------------------------------------------------------------------------------------

constexpr double kCycleTime = 0.05, kKickEvery = 0.005;

struct Cycling {
  double energy_rise = 0;    // the largest E(t) - E(start or latest kick), J
  double energy_scale = 0;   // the kinetic energy of one kick, J
  double slip_excess = -1;   // the largest |delta_t| / delta_t,max - 1, both contacts, all steps
  std::int64_t at_limit = 0; // contact-steps at the slip limit (|delta_t| / delta_t,max > 1 - 1e-9)
  double load_min = 1e300;   // a wall contact's elastic normal load over its mean, extremes
  double load_max = 0;
  int cycles = 0; // a wall contact's load falling from above its mean to below 1/4 (both walls)
  double sag = 0; // how far the sphere slid down, m
  double preload_sag = 0; // of which before the first kick
  bool held = true;       // both contacts held history at every step
  bool finite = true;
};

// Elastic energy of the Mindlin spring at |delta_t| = s (physics.md 1.4, at fixed F_cn).
double mindlin_energy(double f_cn, double mu, double s, double s_max) {
  const double x = std::min(s / s_max, 1.0);
  return mu * f_cn * (s - 0.4 * s_max * (1 - std::pow(1 - x, 2.5)));
}

// Sets the sphere's sideways velocity through restore(): the checkpoint path, so the state and
// every contact's history carry over and the change is a prescribed impulse.
void kick(Simulation& sim, double vx) {
  Particles p = sim.particles();
  for (std::size_t i = 0; i < p.n_owned; ++i) p.v[i].x() = vx;
  sim.restore(sim.step_index(), sim.next_id(), sim.particles_expected(), sim.feed().state(), p,
              sim.history());
}

Cycling run_cycling(double dt, bool damped_normal) {
  constexpr int kSp = 0;
  const double r = phys::radius(kSp), m = phys::mass(kSp), mu = 0.6; // mu_pw, Table 2
  // The mean overlap: each wall's mu F_n is 2.5 times the half weight it holds.
  const double delta0 = phys::static_overlap(kSp, 2.5 * 0.5 * m * phys::kG0 / mu);
  const double a = r - delta0; // the walls' distance from the start position
  Scene s = phys::box_scene(dt, Vec3(-0.004, -0.004, -0.012), Vec3(0.004, 0.004, 0.004));
  s.gravity = Vec3(0, 0, -phys::kG0);
  s.time.allow_large_dt = true;
  if (!damped_normal) s.contact.normal = NormalModel::Hertz; // the cycles go on
  s.walls = {{"left", plane(Vec3(-a, 0, 0), Vec3::UnitX())},
             {"right", plane(Vec3(a, 0, 0), -Vec3::UnitX())}};
  s.particles = {scenes::particle(kSp, Vec3::Zero())};
  Simulation sim(s, Comm());
  // The kick: the sideways speed that takes one overlap from delta0 to 0.1 delta0 (the other to
  // 1.9 delta0) without damping; the damped law loses part of it in the first swing, so it gets
  // 1.5 times the speed (its first unloading then reaches about 1 % of the mean load).
  const double swing = phys::hertz_energy(r, 1.9 * delta0) + phys::hertz_energy(r, 0.1 * delta0) -
                       2 * phys::hertz_energy(r, delta0);
  const double v_kick = std::sqrt(2 * swing / m) * (damped_normal ? 1.5 : 1.0);
  Cycling c;
  c.energy_scale = 0.5 * m * v_kick * v_kick;
  const double ratio_max = phys::slip_ratio(mu); // delta_t,max / delta_n
  const double f0 = phys::hertz_force(r, delta0);
  const auto overlap = [&](const Particles& p, int wall) {
    return r - (wall == 0 ? p.x[0].x() + a : a - p.x[0].x());
  };
  const auto slip_of = [](const HistoryRecord& h) {
    return Vec3(h.value[0], h.value[1], h.value[2]).norm();
  };
  const auto energy = [&](const Particles& p, const std::vector<HistoryRecord>& hist) {
    double e = kinetic_energy(p) + m * phys::kG0 * p.x[0].z();
    for (int w = 0; w < 2; ++w) {
      const double dn = overlap(p, w);
      if (dn <= 0) continue;
      e += phys::hertz_energy(r, dn);
      for (const HistoryRecord& h : hist)
        if (h.partner == wall_partner(w))
          e += mindlin_energy(phys::hertz_force(r, dn), mu, slip_of(h), ratio_max * dn);
    }
    return e;
  };
  const auto steps = static_cast<std::int64_t>(std::llround(kCycleTime / dt));
  const auto every = static_cast<std::int64_t>(std::llround(kKickEvery / dt));
  double reference = energy(sim.particles(), {}), sign = 1; // from the start, then each kick
  bool above[2] = {false, false}; // a wall's load has been above its mean since below 1/4
  for (std::int64_t k = 0; k < steps; ++k) {
    if (k % every == 0 && k > 0 && (damped_normal || k == every)) {
      if (k == every) c.preload_sag = -sim.particles().x[0].z();
      kick(sim, sign * v_kick);
      sign = -sign;
      reference = energy(sim.particles(), sim.history());
    }
    sim.step();
    const Particles& p = sim.particles();
    if (!p.x[0].allFinite() || !p.v[0].allFinite() || !p.omega[0].allFinite()) {
      c.finite = false;
      return c;
    }
    const std::vector<HistoryRecord> hist = sim.history();
    if (hist.size() != 2) c.held = false;
    for (const HistoryRecord& h : hist) {
      const double dn = overlap(p, static_cast<int>(-h.partner - 1));
      const double x = slip_of(h) / (ratio_max * dn);
      c.slip_excess = std::max(c.slip_excess, x - 1);
      if (x > 1 - 1e-9) ++c.at_limit;
      c.load_min = std::min(c.load_min, phys::hertz_force(r, dn) / f0);
      c.load_max = std::max(c.load_max, phys::hertz_force(r, dn) / f0);
    }
    c.energy_rise = std::max(c.energy_rise, energy(p, hist) - reference);
    if (k >= every) {
      for (int w = 0; w < 2; ++w) {
        const double load = phys::hertz_force(r, std::max(overlap(p, w), 0.0)) / f0;
        if (above[w] && load < 0.25) ++c.cycles;
        if (load > 1) above[w] = true;
        if (load < 0.25) above[w] = false;
      }
    }
  }
  c.sag = -sim.particles().x[0].z();
  return c;
}

} // namespace

TEST(StabilityH4, CagedGrainDoesNotChatterAndComesToRest) {
  for (double dt : {kPaperDt, kFineDt}) {
    const Cage c = run_cage(dt);
    ASSERT_TRUE(c.finite) << "dt " << dt;
    ASSERT_EQ(c.envelope.size(), 10u);
    print_windows("slip envelope (m/s)", dt, c.envelope);
    print_windows("grain spin (rad/s)", dt, c.spin);
    print_windows("grain zigzag (rad/s)", dt, c.zigzag);
    const double peak = *std::max_element(c.envelope.begin(), c.envelope.end());
    std::printf("H4 dt %.2e: last 5 ms: slip envelope %.2e of its peak, zigzag %.2e rad/s, "
                "kinetic energy %.2e J (peak %.2e J), largest |v| or R|w| %.2e m/s; the grain "
                "has %d contacts\n",
                dt, c.envelope.back() / peak, c.zigzag.back(), c.kinetic_last, c.kinetic_peak,
                c.speed_last, c.grain_contacts);
    EXPECT_EQ(c.grain_contacts, 3) << "the grain left its cage, dt " << dt;
    expect_falling(c.envelope, "the slip envelope", dt);
    expect_falling(c.spin, "the grain's spin", dt);
    expect_falling(c.zigzag, "the grain's zigzag", dt);
    // Measured in the last 5 ms (paper's step / fine step): envelope 5.3e-6 / 2.8e-6 of its peak
    // (7.2e-2 m/s at the impact), zigzag 4.7e-6 / 9e-10 rad/s (at the paper's step the grain's
    // rotational contact mode has only ~10 steps per period, an estimate, so part of it is
    // resolved motion), kinetic energy 7.3e-17 / 3.8e-17 J (1e-10 of its peak), largest |v| or
    // R |w| 1.2e-6 / 0.9e-6 m/s.
    EXPECT_LT(c.envelope.back() / peak, 1e-5) << "dt " << dt;
    EXPECT_LT(c.zigzag.back(), 1e-5) << "dt " << dt;
    EXPECT_LT(c.kinetic_last, 1.5e-16) << "dt " << dt;
    EXPECT_LT(c.speed_last, 2e-6) << "dt " << dt;
  }
}

TEST(StabilityH9, NormalLoadCyclingCreatesNoEnergyAndKeepsTheSlipLimit) {
  for (bool damped : {false, true})
    for (double dt : {kPaperDt, kFineDt}) {
      const Cycling c = run_cycling(dt, damped);
      const char* law = damped ? "damped" : "undamped";
      ASSERT_TRUE(c.finite) << law << ", dt " << dt;
      std::printf("H9 %s normal law, dt %.2e: largest energy rise %.3e J = %.3e of a kick's "
                  "%.3e J; |delta_t|/delta_t,max - 1 at most %.2e (%lld contact-steps at the "
                  "limit); %d deep unloadings (both walls), load %.3f-%.3f of the mean; slid down "
                  "%.3e m (%.3e m "
                  "taking up the weight)\n",
                  law, dt, c.energy_rise, c.energy_rise / c.energy_scale, c.energy_scale,
                  c.slip_excess, static_cast<long long>(c.at_limit), c.cycles, c.load_min,
                  c.load_max, c.sag, c.preload_sag);
      // The case is what it says: the history held throughout, deep unloadings, sliding.
      EXPECT_TRUE(c.held) << "a contact opened (its history was lost): " << law << ", dt " << dt;
      EXPECT_LT(c.load_min, 0.05) << "the unloading is too mild to test: " << law;
      EXPECT_GE(c.cycles, damped ? 5 : 100) << law << ", dt " << dt;
      EXPECT_GT(c.at_limit, 0) << "no contact reached its slip limit: " << law << ", dt " << dt;
      // Measured 0: a sliding contact's |delta_t| lands on delta_t,max to the last bit. The bound
      // leaves the few ulps by which the engine's mu E* / (4 G*) and the formula here may round
      // apart (without the truncation the excess is 3-10).
      EXPECT_LT(c.slip_excess, 1e-12) << law << ", dt " << dt;
      // Measured 3.9e-3 of a kick's energy at the paper's step, in the two steps after the kick
      // (undamped law), before the sliding dissipates: velocity Verlet's energy error for the
      // normal oscillation, omega_n dt = 0.25 here, of order (omega_n dt)^2 / 8 = 8e-3. It falls
      // as dt^2 (2.1e-4 at 1.5e-5 s) until the sliding outruns it: 0 at 1e-5 s and below, and 0
      // for the damped law at both steps. The fine step's bound is the paper step's scaled by
      // dt^2.
      EXPECT_LT(c.energy_rise / c.energy_scale, dt > kFineDt ? 5e-3 : 2.5e-4)
          << law << ", dt " << dt;
    }
}
