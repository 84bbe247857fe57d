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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <vector>

using namespace segdem;

namespace {

constexpr int kWall = -1;

struct HeadOn {
  double e = 0;         // rebound / approach relative normal speed
  double t_c = 0;       // contact duration (interpolated zero crossings of the overlap)
  double delta_max = 0; // peak overlap (largest sample refined by a parabola)
};

// Head-on impact at relative speed v of species a on species b (or the floor), no gravity,
// with the paper's contact law (damped Hertz + Mindlin + rolling; the tangential and rolling
// parts stay idle in a head-on impact) changed as `tune` says.
//
// Contact phase: the bodies start (3 + phase) v dt apart, so they touch `phase` of a step after
// the end of step 3. phase = 0 is the most favourable case (the first contact step lands when
// the spheres touch, with zero overlap); phase -> 1 puts the first force evaluation almost a
// full step of penetration v dt into the contact.
template <class Tune>
HeadOn head_on(int a, int b, double v, double dt, double phase, Tune tune) {
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02));
  tune(s.contact);
  const double ra = phys::radius(a);
  const double gap = (3.0 + phase) * v * dt;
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
  std::vector<double> d_in; // overlaps during the contact
  const auto max_steps = static_cast<long>(5.0 * tc0 / dt) + 20;
  for (long k = 0; k < max_steps && t_end < 0; ++k) {
    sim.step();
    const double d = overlap(sim.particles());
    const double t = sim.time();
    if (t_start < 0 && d > 0) t_start = t - dt * d / (d - prev);
    if (t_start >= 0 && d <= 0) t_end = t - dt * d / (d - prev);
    if (t_start >= 0) d_in.push_back(d);
    prev = d;
  }
  const auto top = std::max_element(d_in.begin(), d_in.end()) - d_in.begin();
  r.delta_max = top > 0 && top + 1 < static_cast<long>(d_in.size())
                    ? phys::parabolic_peak(d_in[top - 1], d_in[top], d_in[top + 1])
                    : d_in[top];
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
const Pair kPairs[] = {
    {"SS", 0, 0}, {"LS", 1, 0}, {"LL", 1, 1}, {"SWall", 0, kWall}, {"LWall", 1, kWall}};
const double kSpeeds[] = {0.05, 0.5, 1.0, 3.0};
const double kPhases[] = {0.0, 0.25, 0.5, 0.75};

// Phase-averaged (signed) and worst-phase (absolute) relative error of one quantity.
struct PhaseStats {
  double sum = 0, worst = 0;
  int n = 0;
  void add(double rel) {
    sum += rel;
    worst = std::max(worst, std::abs(rel));
    ++n;
  }
  double mean() const { return n ? sum / n : 0.0; }
};

// Exact values of the scale-free impact at c_n = 0.3, C = 8 (physics.md 1.3), checked against
// the printed digits. RK4 at h = 2e-5 reproduces the unclamped closed form to 7e-8.
const phys::ScaledImpact& reference(bool clamp) {
  static const phys::ScaledImpact ref[2] = {phys::scaled_impact(0.3, 8, false),
                                            phys::scaled_impact(0.3, 8, true)};
  return ref[clamp ? 1 : 0];
}

TEST(Restitution, ScaledReferenceMatchesSection13) {
  const phys::ScaledImpact no = reference(false), cl = reference(true);
  std::printf("scale-free impact, c_n = 0.3, C = 8: no clamp e %.7f tau_c %.6f x_max %.6f; "
              "clamp e %.7f tau_c %.6f x_max %.6f (undamped x_max %.6f)\n",
              no.e, no.tau_c, no.x_max, cl.e, cl.tau_c, cl.x_max, std::pow(1.25, 0.4));
  // The integrator against the exact unclamped restitution (RK4 converges only at first order in
  // h here, because of the x^0.25 at the ends of the contact: 6.8e-8 at h = 2e-5, 2e-8 at 1e-5).
  EXPECT_NEAR(no.e, phys::restitution_closed_form(0.3, 8), 2e-7);
  // Against the printed digits of physics.md 1.3 and 3(b) (half a unit of the last digit).
  EXPECT_NEAR(no.e, 0.3352, 5e-5);
  EXPECT_NEAR(cl.e, 0.4231, 5e-5);
  // physics.md prints 3.767; the converged value is 3.76647 (h = 4e-5 ... 1e-5 agree to 1e-7),
  // which rounds to 3.766, so the printed last digit is off by one: allow one unit.
  EXPECT_NEAR(no.tau_c, 3.767, 1e-3);
  EXPECT_NEAR(cl.tau_c, 3.678, 5e-4);
  EXPECT_NEAR(no.x_max / std::pow(1.25, 0.4), 0.709, 5e-4);
  EXPECT_NEAR(cl.x_max, no.x_max, 1e-12) << "the clamp acts only after the peak";
  // Undamped: tau_c(0) = 3.218 = 2.94328 (5/4)^(2/5) (physics.md 1.3 and 2).
  const phys::ScaledImpact el = phys::scaled_impact(0.0, 8, false);
  EXPECT_NEAR(el.tau_c, 2.94328 * std::pow(1.25, 0.4), 1e-5);
  EXPECT_NEAR(el.e, 1.0, 1e-9);
}

// One head-on impact of every pair type x speed x contact phase at c_n = 0.3, C = 8, with or
// without the clamp, against the scale-free reference: relative errors of e, t_c and delta_max,
// phase-averaged and worst-phase per pair and speed.
struct Sweep {
  PhaseStats e, t_c, delta_max;
};
Sweep sweep(const Pair& pr, double v, bool clamp) {
  const phys::ScaledImpact& ref = reference(clamp);
  const double ms = phys::m_star(pr.a, pr.b), rs = phys::r_star(pr.a, pr.b);
  const double d0 = phys::impact_length(ms, rs, v);
  Sweep out;
  for (double phase : kPhases) {
    const HeadOn r = head_on(pr.a, pr.b, v, step_for(pr.a, pr.b, 3.0), phase, [&](ContactSpec& c) {
      c.cn = 0.3;
      c.clamp_normal = clamp;
    });
    out.e.add(r.e / ref.e - 1.0);
    out.t_c.add(r.t_c / (ref.tau_c * d0 / v) - 1.0);
    out.delta_max.add(r.delta_max / (ref.x_max * d0) - 1.0);
  }
  std::printf("%s %-5s v = %4.2f m/s: e %+.2e avg %.2e worst | t_c %+.2e avg %.2e worst | "
              "delta_max %+.2e avg %.2e worst\n",
              clamp ? "clamp   " : "no clamp", pr.name, v, out.e.mean(), out.e.worst,
              out.t_c.mean(), out.t_c.worst, out.delta_max.mean(), out.delta_max.worst);
  return out;
}

// physics.md 3(b): e(c_n = 0.3, C = 8) = 0.4231 clamped, 0.3352 unclamped, at every speed, for
// every pair and every contact phase. One step per pair for all speeds, t_c(3 m/s)/100 (t_c/124
// at 1 m/s, t_c/226 at 0.05 m/s): with a step proportional to t_c(v) the discrete problem would be
// scale-invariant too, and the speed independence would be tested less severely. At a fixed
// dt / t_c the discrete problem is the same for every pair, so the pairs differ only through the
// pair constants, which is what they test.
//
// Errors: the scheme is first order in dt when damping is on (physics.md 8.3), and the measured
// worst-phase errors are very nearly k dt / t_c(v) (t_c(v): the undamped Hertz time at the test
// speed; dt / t_c(v) = 4.4e-3 at 0.05 m/s ... 1.0e-2 at 3 m/s). Measured k (worst over pairs,
// speeds, phases; every pair gives the same, since dt / t_c is the same for all):
//   clamp:    e 0.474, t_c 0.429, delta_max 0.648;
//   no clamp: e 0.763, t_c 0.400, delta_max 0.648.
// Bounds: about 1.5x those, i.e. 0.7 / 0.65 / 0.95 (clamp) and 1.1 / 0.6 / 0.95 (no clamp) times
// dt / t_c(v). Phase 0 alone (the set-up before the sweep) gave |e error| <= 2e-4 clamped and
// <= 2.4e-3 unclamped, but no better t_c or delta_max. Near phase 1 the error of e changes
// steeply (the first contact step sees a tiny overlap, and the damping goes as delta^(1/4)):
// measured at 3 m/s, phase 0.9 is as bad as 0.75, phase 0.99 in between.
struct Bounds {
  double e, t_c, delta_max; // k of the bound k dt / t_c(v)
};
void check_sweep(bool clamp, const Bounds& k) {
  for (const Pair& pr : kPairs) {
    PhaseStats all_e, all_t, all_d;
    for (double v : kSpeeds) {
      const double ms = phys::m_star(pr.a, pr.b), rs = phys::r_star(pr.a, pr.b);
      const double ratio = step_for(pr.a, pr.b, 3.0) / phys::hertz_contact_time(ms, rs, v);
      const Bounds bound{k.e * ratio, k.t_c * ratio, k.delta_max * ratio};
      const Sweep s = sweep(pr, v, clamp);
      std::printf("    worst / (dt/t_c) = %.3f (e), %.3f (t_c), %.3f (delta_max)\n",
                  s.e.worst / ratio, s.t_c.worst / ratio, s.delta_max.worst / ratio);
      EXPECT_LE(s.e.worst, bound.e) << pr.name << " at v = " << v << " m/s: e";
      EXPECT_LE(s.t_c.worst, bound.t_c) << pr.name << " at v = " << v << " m/s: t_c";
      EXPECT_LE(s.delta_max.worst, bound.delta_max) << pr.name << " at v = " << v << ": delta_max";
      all_e.sum += s.e.mean();
      all_t.sum += s.t_c.mean();
      all_d.sum += s.delta_max.mean();
      all_e.worst = std::max(all_e.worst, s.e.worst);
      all_t.worst = std::max(all_t.worst, s.t_c.worst);
      all_d.worst = std::max(all_d.worst, s.delta_max.worst);
      ++all_e.n, ++all_t.n, ++all_d.n;
    }
    std::printf("SUMMARY %s %-5s: e avg %+.2e worst %.2e | t_c avg %+.2e worst %.2e | "
                "delta_max avg %+.2e worst %.2e\n",
                clamp ? "clamp   " : "no clamp", pr.name, all_e.mean(), all_e.worst, all_t.mean(),
                all_t.worst, all_d.mean(), all_d.worst);
  }
}

TEST(Restitution, Cn03ClampedPhaseSweep) {
  check_sweep(true, Bounds{0.7, 0.65, 0.95});
}

TEST(Restitution, Cn03UnclampedPhaseSweep) {
  check_sweep(false, Bounds{1.1, 0.6, 0.95});
}

// The table of physics.md 1.3 (with the 8.8 correction) by simulation: S-S at 1 m/s, both damping
// roots, with and without clamp, for the c_n where e >= 0.1, at four contact phases. The engine
// is compared with the exact values (closed form without clamp, the scale-free RK4 with clamp),
// and those with the printed three digits (half a unit of the last digit).
// Step t_c/400: the first-order step bias of physics.md 8.3 grows with c_n; for c_n = 0.5 without
// clamp it is -1.4 % at t_c/100, -0.8 % at t_c/200 and -0.3 % at t_c/400 (measured, converging to
// the closed form 0.1279). The error grows faster than c_n, so each row has its own bound, about
// 1.5x the worst relative error measured over its four columns and four phases:
//   c_n 0.10: 2.4e-4 (C 6, no clamp); 0.20: 6.9e-4 (C 6, no clamp); 0.50: 4.7e-3 (C 8, no
//   clamp); 0.80: 4.2e-3 (C 8, clamp).
TEST(Restitution, TableOfSection13BySimulation) {
  struct Row {
    double cn;
    double e8, e8c, e6, e6c; // C=8 no clamp, C=8 clamp, C=6 no clamp, C=6 clamp
    double bound;            // relative, worst phase
  };
  const Row rows[] = {{0.10, 0.707, 0.725, 0.741, 0.755, 3.5e-4},
                      {0.20, 0.494, 0.545, 0.545, 0.587, 1.0e-3},
                      {0.50, 0.128, 0.273, 0.184, 0.313, 7.0e-3},
                      {0.80, 0.0, 0.161, 0.0, 0.191, 6.5e-3}};
  const double dt = step_for(0, 0, 1.0) / 4.0;
  double worst = 0;
  for (const Row& row : rows) {
    for (int root : {8, 6}) {
      for (bool clamp : {false, true}) {
        const double table = root == 8 ? (clamp ? row.e8c : row.e8) : (clamp ? row.e6c : row.e6);
        if (table < 0.1) continue;
        const double exact = phys::scaled_impact(row.cn, root, clamp).e;
        EXPECT_NEAR(exact, table, 5e-4) << "printed table, cn = " << row.cn << ", C = " << root;
        PhaseStats st;
        for (double phase : kPhases) {
          const HeadOn r = head_on(0, 0, 1.0, dt, phase, [&](ContactSpec& c) {
            c.cn = row.cn;
            c.damping_root = root;
            c.clamp_normal = clamp;
          });
          st.add(r.e / exact - 1.0);
        }
        worst = std::max(worst, st.worst);
        std::printf("cn %.2f C %d %s: exact e %.6f (table %.3f), phase-avg error %+.2e, "
                    "worst phase %.2e\n",
                    row.cn, root, clamp ? "clamp   " : "no clamp", exact, table, st.mean(),
                    st.worst);
        EXPECT_LE(st.worst, row.bound)
            << "cn = " << row.cn << ", C = " << root << (clamp ? ", clamp" : ", no clamp");
      }
    }
  }
  std::printf("table by simulation: worst relative error %.2e\n", worst);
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

// The clamped restitution the deck key contact.restitution is mapped through: the library's
// integration against this file's scale-free reference and physics.md 1.3's table, and its
// inverse.
TEST(Restitution, ClampedMappingAndItsInverse) {
  for (const double cn : {0.05, 0.1, 0.3, 0.5, 0.8, 1.0})
    for (const int root : {8, 6})
      EXPECT_NEAR(restitution_clamped(cn, root), phys::scaled_impact(cn, root, true).e, 2e-7)
          << "cn " << cn << ", C " << root;
  EXPECT_NEAR(restitution_clamped(0.3, 8), 0.4231, 5e-5);
  EXPECT_NEAR(restitution_clamped(1.0, 8), 0.1196, 5e-5);
  EXPECT_NEAR(restitution_clamped(0.5, 6), 0.3134, 5e-5);
  EXPECT_NEAR(restitution_clamped(0.0, 8), 1.0, 1e-7);
  for (const double e : {0.15, 0.3, 0.4231, 0.5, 0.7, 0.9, 0.99})
    for (const int root : {8, 6}) {
      const std::optional<double> cn = cn_for_restitution_clamped(e, root);
      ASSERT_TRUE(cn) << "e " << e;
      EXPECT_NEAR(restitution_clamped(*cn, root), e, 1e-9) << "e " << e << ", C " << root;
    }
  EXPECT_NEAR(*cn_for_restitution_clamped(0.4231, 8), 0.3, 2e-4);
  // Below e(cn = 1) no cn in the deck's range gives it.
  EXPECT_FALSE(cn_for_restitution_clamped(0.1, 8));
  EXPECT_FALSE(cn_for_restitution_clamped(1.1, 8));
}

} // namespace
