// Restitution of the Table 1 damping law (physics.md 1.3, 3(b), 8.3): e depends on c_n only,
// not on speed, size or pair; e(c_n = 0.3) = 0.4231 with the clamp F_n >= 0 and 0.3352 without.
// Also the closed form e(c_n) and its inverse.
//
// Step: dt = t_c / 100 with t_c the *undamped* Hertz time of the case (physics.md 2); the damped
// contact lasts 14-17 % longer, so this is about t_c,damped / 115. physics.md 8.3: velocity
// Verlet with the damping at the half-step velocity is biased by about -1 % at t_c/50, so a 1 %
// test needs t_c/100 or finer.
#include "physics_helpers.hpp"
#include "segdem/materials.hpp"
#include "segdem/simulation.hpp"

#include <cstdio>
#include <gtest/gtest.h>
#include <string>

using namespace segdem;

namespace {

constexpr int kWall = -1;

struct HeadOn {
  double e = 0;         // rebound / approach relative normal speed
  double t_c = 0;       // contact duration (interpolated zero crossings of the overlap)
  double delta_max = 0; // peak overlap
};

// Head-on impact at relative speed v of species a on species b (or the floor), no gravity,
// with the paper's contact law (damped Hertz + Mindlin + rolling; the tangential and rolling
// parts stay idle in a head-on impact) changed as `tune` says.
template <class Tune>
HeadOn head_on(int a, int b, double v, double dt, Tune tune) {
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
  tune(s.contact);
  const double ra = phys::radius(a);
  const double gap = 3.0 * v * dt;
  const bool wall = b == kWall;
  if (wall) {
    s.walls = {scenes::floor_wall(0.0)};
    s.particles = {scenes::particle(a, Vec3(0, 0, ra + gap), Vec3(0, 0, -v))};
  } else {
    const double rb = phys::radius(b);
    s.particles = {scenes::particle(a, Vec3(-(ra + 0.5 * gap), 0, 0), Vec3(0.5 * v, 0, 0)),
                   scenes::particle(b, Vec3(rb + 0.5 * gap, 0, 0), Vec3(-0.5 * v, 0, 0))};
  }
  Simulation sim(s, Comm());
  auto overlap = [&](const Particles& p) {
    const std::size_t i = phys::find_id(p, 0);
    if (wall) return ra - p.x[i].z();
    const std::size_t j = phys::find_id(p, 1);
    return ra + phys::radius(b) - (p.x[j] - p.x[i]).norm();
  };
  const double tc0 = phys::hertz_contact_time(phys::m_star(a, b), phys::r_star(a, b), v);
  HeadOn r;
  double prev = overlap(sim.particles()), t_start = -1, t_end = -1;
  const auto max_steps = static_cast<long>(5.0 * tc0 / dt) + 20;
  for (long k = 0; k < max_steps && t_end < 0; ++k) {
    sim.step();
    const double d = overlap(sim.particles());
    const double t = sim.time();
    if (t_start < 0 && d > 0) t_start = t - dt * d / (d - prev);
    if (t_start >= 0 && d <= 0) t_end = t - dt * d / (d - prev);
    r.delta_max = std::max(r.delta_max, d);
    prev = d;
  }
  sim.run_steps(3); // free flight: the velocities no longer change
  const Particles& p = sim.particles();
  const std::size_t i = phys::find_id(p, 0);
  r.e = wall ? p.v[i].z() / v : (p.v[phys::find_id(p, 1)].x() - p.v[i].x()) / v;
  r.t_c = t_end - t_start;
  return r;
}

double step_for(int a, int b, double v) {
  return phys::hertz_contact_time(phys::m_star(a, b), phys::r_star(a, b), v) / 100.0;
}

struct Pair {
  const char* name;
  int a, b;
};
const Pair kPairs[] = {{"SS", 0, 0}, {"LS", 1, 0}, {"LWall", 1, kWall}};
const double kSpeeds[] = {0.05, 0.5, 1.0, 3.0};

// physics.md 3(b): e(c_n = 0.3, C = 8) = 0.4231 clamped, 0.3352 unclamped, within 1 % at every
// speed and for every pair. One step per pair for all speeds, t_c(3 m/s)/100 (t_c/226 at
// 0.05 m/s): with a step proportional to t_c(v) the discrete problem would be scale-invariant
// too, and the speed independence would be tested less severely.
TEST(Restitution, Cn03ClampedIsSpeedAndPairIndependent) {
  for (const Pair& pr : kPairs) {
    for (double v : kSpeeds) {
      const HeadOn r = head_on(pr.a, pr.b, v, step_for(pr.a, pr.b, 3.0), [](ContactSpec& c) {
        c.cn = 0.3;
        c.clamp_normal = true;
      });
      EXPECT_NEAR(r.e, 0.4231, 0.01 * 0.4231) << pr.name << " at v = " << v << " m/s";
      std::printf("%-6s v = %4.2f m/s: e = %.5f (expected 0.4231, %+.2f %%)\n", pr.name, v, r.e,
                  100.0 * (r.e / 0.4231 - 1.0));
    }
  }
}

TEST(Restitution, Cn03UnclampedIsSpeedAndPairIndependent) {
  for (const Pair& pr : kPairs) {
    for (double v : kSpeeds) {
      const HeadOn r = head_on(pr.a, pr.b, v, step_for(pr.a, pr.b, 3.0), [](ContactSpec& c) {
        c.cn = 0.3;
        c.clamp_normal = false;
      });
      EXPECT_NEAR(r.e, 0.3352, 0.01 * 0.3352) << pr.name << " at v = " << v << " m/s";
      std::printf("%-6s v = %4.2f m/s: e = %.5f (expected 0.3352, %+.2f %%)\n", pr.name, v, r.e,
                  100.0 * (r.e / 0.3352 - 1.0));
    }
  }
}

// Contact duration t_c = tau_c delta_0 / v with delta_0 = (m* v^2 / K)^(2/5); tau_c = 3.678
// (clamp) and 3.767 (no clamp) at c_n = 0.3; the peak overlap is 0.709 of the undamped one
// (physics.md 1.3). Checked for S-S and L-wall at 1 m/s, within 1 %.
TEST(Restitution, Cn03ContactDurationAndPeakOverlap) {
  const Pair cases[] = {{"SS", 0, 0}, {"LWall", 1, kWall}};
  for (const Pair& pr : cases) {
    const double v = 1.0, ms = phys::m_star(pr.a, pr.b), rs = phys::r_star(pr.a, pr.b);
    const double delta0 = std::pow(ms * v * v / phys::hertz_k(rs), 0.4);
    const double dmax_undamped = phys::hertz_delta_max(ms, rs, v);
    for (bool clamp : {true, false}) {
      const HeadOn r = head_on(pr.a, pr.b, v, step_for(pr.a, pr.b, 3.0), [&](ContactSpec& c) {
        c.cn = 0.3;
        c.clamp_normal = clamp;
      });
      const double tau = clamp ? 3.678 : 3.767;
      EXPECT_NEAR(r.t_c, tau * delta0 / v, 0.01 * tau * delta0 / v)
          << pr.name << (clamp ? " clamped" : " unclamped");
      EXPECT_NEAR(r.delta_max, 0.709 * dmax_undamped, 0.01 * 0.709 * dmax_undamped)
          << pr.name << (clamp ? " clamped" : " unclamped");
    }
  }
}

// The table of physics.md 1.3 (with the 8.8 correction) by simulation: S-S at 1 m/s, both damping
// roots, with and without clamp, for the c_n where e >= 0.1 (below that the three printed digits
// are coarser than 1 %). Tolerance: 1 % plus half a unit of the table's last digit.
// Step t_c/400: the first-order step bias of physics.md 8.3 grows with c_n; for c_n = 0.5 without
// clamp it is -1.4 % at t_c/100, -0.8 % at t_c/200 and -0.3 % at t_c/400 (measured, converging to
// the closed form 0.1279).
TEST(Restitution, TableOfSection13BySimulation) {
  struct Row {
    double cn;
    double e8, e8c, e6, e6c; // C=8 no clamp, C=8 clamp, C=6 no clamp, C=6 clamp
  };
  const Row rows[] = {{0.10, 0.707, 0.725, 0.741, 0.755},
                      {0.20, 0.494, 0.545, 0.545, 0.587},
                      {0.50, 0.128, 0.273, 0.184, 0.313},
                      {0.80, 0.0, 0.161, 0.0, 0.191}};
  const double dt = step_for(0, 0, 1.0) / 4.0;
  for (const Row& row : rows) {
    for (int root : {8, 6}) {
      for (bool clamp : {false, true}) {
        const double expect = root == 8 ? (clamp ? row.e8c : row.e8) : (clamp ? row.e6c : row.e6);
        if (expect < 0.1) continue;
        const HeadOn r = head_on(0, 0, 1.0, dt, [&](ContactSpec& c) {
          c.cn = row.cn;
          c.damping_root = root;
          c.clamp_normal = clamp;
        });
        std::printf("cn %.2f C %d %s: e = %.5f (table %.3f)\n", row.cn, root,
                    clamp ? "clamp   " : "no clamp", r.e, expect);
        EXPECT_NEAR(r.e, expect, 0.01 * expect + 5e-4)
            << "cn = " << row.cn << ", C = " << root << (clamp ? ", clamp" : ", no clamp");
      }
    }
  }
}

// Closed form e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = c_n sqrt(3C/20), against the table
// (unclamped columns, three digits) and against its own formula. Tolerance for the table: half a
// unit of the last digit plus 1e-5, because one printed entry sits on a rounding boundary
// (C = 6, c_n = 0.3: the closed form is 0.393496, printed 0.394).
TEST(Restitution, UnclampedClosedFormMatchesTable) {
  struct Row {
    double cn, e8, e6;
  };
  const Row rows[] = {{0.00, 1.000, 1.000}, {0.05, 0.842, 0.861}, {0.10, 0.707, 0.741},
                      {0.15, 0.593, 0.637}, {0.20, 0.494, 0.545}, {0.25, 0.409, 0.464},
                      {0.30, 0.335, 0.394}, {0.35, 0.271, 0.331}, {0.40, 0.216, 0.276},
                      {0.50, 0.128, 0.184}, {0.60, 0.065, 0.114}, {0.80, 0.003, 0.026},
                      {1.00, 0.000, 0.000}};
  for (const Row& r : rows) {
    EXPECT_NEAR(restitution_unclamped(r.cn, 8), r.e8, 5e-4 + 1e-5) << "cn = " << r.cn << ", C=8";
    EXPECT_NEAR(restitution_unclamped(r.cn, 6), r.e6, 5e-4 + 1e-5) << "cn = " << r.cn << ", C=6";
    for (int root : {8, 6}) {
      const double zeta = r.cn * std::sqrt(3.0 * root / 20.0);
      const double e = zeta >= 1 ? 0.0 : std::exp(-phys::kPiD * zeta / std::sqrt(1 - zeta * zeta));
      EXPECT_NEAR(restitution_unclamped(r.cn, root), e, 1e-14);
    }
  }
  // The four-digit value used throughout, and zeta >= 1 means no rebound.
  EXPECT_NEAR(restitution_unclamped(0.3, 8), 0.3352, 5e-5);
  EXPECT_EQ(restitution_unclamped(1.0 / std::sqrt(1.2), 8), 0.0);
}

// Round trip e -> c_n -> e for e = 0.20 ... 0.95, and the printed inverse
// c_n = -ln e / sqrt((6/5)(pi^2 + ln^2 e)) for C = 8.
TEST(Restitution, InverseMappingRoundTrip) {
  for (int k = 0; k <= 15; ++k) {
    const double e = 0.20 + 0.05 * k;
    for (int root : {8, 6}) {
      const double cn = cn_for_restitution_unclamped(e, root);
      EXPECT_GT(cn, 0.0);
      EXPECT_NEAR(restitution_unclamped(cn, root), e, 1e-12) << "e = " << e << ", C = " << root;
    }
    const double l = std::log(e);
    const double cn8 = -l / std::sqrt(1.2 * (phys::kPiD * phys::kPiD + l * l));
    EXPECT_NEAR(cn_for_restitution_unclamped(e, 8), cn8, 1e-14) << "e = " << e;
  }
  // LIGGGHTS coefficientRestitution 0.3352 (limitForce off) is c_n = 0.3 (physics.md 1.3).
  EXPECT_NEAR(cn_for_restitution_unclamped(0.3352, 8), 0.3, 1e-4);
}

} // namespace
