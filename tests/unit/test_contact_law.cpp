// Direct unit tests of ContactLaw<...>::evaluate (physics.md 1.2-1.5, 1.8) on hand-made contacts:
// Hertz force at a known overlap, the Table 1 damping and the clamp, the Mindlin check values
// F_t/(mu F_n) = 0.350, 0.646, 0.875, 1 at delta_t/delta_t,max = 0.25, 0.5, 0.75, 1 (history set
// directly), the initial tangential stiffness, sliding truncation and unloading, the Coulomb cap
// from F_cn, torques, and the capped rolling torque. Also the material constants of the section-0
// card as the MaterialTable computes them.
//
// The PairConstants fed to the law are built here from the physics formulas, not taken from the
// MaterialTable (which is checked separately against the card).
#include "physics_helpers.hpp"
#include "segdem/contact/law_registry.hpp"
#include "segdem/materials.hpp"

#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr int kWall = -1;

PairConstants constants(int a, int b, double mu = 0.6, double cn = 0.3, double ct = 0.3,
                        int root = 8, double mu_r = 0.0) {
  PairConstants c;
  c.r_eff = phys::r_star(a, b);
  c.m_eff = phys::m_star(a, b);
  c.e_eff = phys::e_star();
  c.g_eff = phys::g_star();
  c.hertz_k = phys::hertz_k(c.r_eff);
  c.damp_n = cn * std::sqrt(root * c.m_eff * c.e_eff * std::sqrt(c.r_eff));
  c.mu = mu;
  c.slip_ratio = phys::slip_ratio(mu);
  c.damp_t = ct * std::sqrt(6.0 * mu * c.m_eff);
  c.rolling_length = mu_r;
  c.i_eff = b == kWall ? phys::inertia(a) : 1.0 / (1.0 / phys::inertia(a) + 1.0 / phys::inertia(b));
  return c;
}

// A contact along +x (n from i to j) with overlap delta, at rest unless told otherwise.
ContactKinematics kinematics(int a, int b, double delta) {
  ContactKinematics k;
  k.n = Vec3::UnitX();
  k.delta = delta;
  k.u = Vec3::Zero();
  k.w_rel = Vec3::Zero();
  k.arm_i = phys::radius(a) - 0.5 * delta;
  k.arm_j = b == kWall ? 0.0 : phys::radius(b) - 0.5 * delta;
  return k;
}

constexpr double kDt = 1e-6;

// --- normal ------------------------------------------------------------------------------------

// F_cn = (4/3) E* sqrt(R*) delta^1.5 along -n on i: the peak forces of physics.md 3(a) at the peak
// overlaps (three printed digits), and the formula to round-off.
TEST(ContactLaw, HertzForceAtKnownOverlap) {
  const struct {
    int a, b;
    double delta, force;
  } rows[] = {{0, 0, 46.04e-6, 0.0512},
              {1, 1, 115.10e-6, 0.320},
              {1, 0, 55.18e-6, 0.0803},
              {0, kWall, 52.89e-6, 0.0891},
              {1, kWall, 132.22e-6, 0.557}};
  LawHertzElastic law;
  for (const auto& row : rows) {
    const PairConstants c = constants(row.a, row.b);
    double* none = nullptr;
    const ContactResult r = law.evaluate(c, kinematics(row.a, row.b, row.delta), none, kDt);
    const double f = (4.0 / 3.0) * phys::e_star() * std::sqrt(phys::r_star(row.a, row.b)) *
                     std::pow(row.delta, 1.5);
    EXPECT_NEAR(r.force_i.x(), -f, 1e-13 * f);
    EXPECT_EQ(r.force_i.y(), 0.0);
    EXPECT_EQ(r.force_i.z(), 0.0);
    EXPECT_NEAR(r.elastic_normal, f, 1e-13 * f);
    // The table's F_max has three significant digits: half a unit of the last one (was 0.5 %;
    // the formula at the printed overlap is within 5.5e-4 relative, e.g. 0.0803 vs 0.080256).
    const double unit = std::pow(10.0, std::floor(std::log10(row.force)) - 2);
    EXPECT_NEAR(f, row.force, 0.5 * unit) << "physics.md 3(a) F_max";
    EXPECT_EQ(r.torque_i.norm(), 0.0) << "the normal force gives no torque on a sphere";
  }
}

// F_dn = c_n sqrt(8 m* E* sqrt(R* delta)) u_n: 2 sqrt(m* k_n) c_n u_n with k_n = 2 E*
// sqrt(R*delta).
TEST(ContactLaw, DampedNormalForceAndClamp) {
  const double delta = 30e-6, cn = 0.3;
  const PairConstants c = constants(1, 0, 0.6, cn);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double kn = 2.0 * phys::e_star() * std::sqrt(c.r_eff * delta);
  for (double un : {0.4, -0.05}) {
    ContactKinematics k = kinematics(1, 0, delta);
    k.u = Vec3(un, 0, 0); // approaching if > 0
    LawHertzDamped law;
    const ContactResult r = law.evaluate(c, k, nullptr, kDt);
    const double f_dn = cn * 2.0 * std::sqrt(c.m_eff * kn) * un;
    EXPECT_NEAR(-r.force_i.x(), f_cn + f_dn, 1e-12 * f_cn) << "u_n = " << un;
    EXPECT_NEAR(r.elastic_normal, f_cn, 1e-13 * f_cn);
  }
  // Separating fast: the total would be attractive. Clamp on -> zero; off -> attractive.
  ContactKinematics k = kinematics(1, 0, delta);
  k.u = Vec3(-5.0, 0, 0);
  const double f_total = f_cn + cn * 2.0 * std::sqrt(c.m_eff * kn) * -5.0;
  ASSERT_LT(f_total, 0.0);
  LawHertzDamped clamped, free;
  clamped.options.clamp_normal = true;
  free.options.clamp_normal = false;
  EXPECT_EQ(clamped.evaluate(c, k, nullptr, kDt).force_i.x(), 0.0);
  EXPECT_NEAR(-free.evaluate(c, k, nullptr, kDt).force_i.x(), f_total, 1e-12 * f_cn);
  // The 6-root variant (physics.md 1.2): sqrt(6/8) of the damping.
  const PairConstants c6 = constants(1, 0, 0.6, cn, 0.3, 6);
  ContactKinematics k2 = kinematics(1, 0, delta);
  k2.u = Vec3(0.4, 0, 0);
  const double f6 = -LawHertzDamped{}.evaluate(c6, k2, nullptr, kDt).force_i.x();
  EXPECT_NEAR(f6 - f_cn, std::sqrt(6.0 / 8.0) * cn * 2.0 * std::sqrt(c.m_eff * kn) * 0.4,
              1e-12 * f_cn);
}

// --- tangential --------------------------------------------------------------------------------

// delta_t,max = mu (2 - nu)/(2 (1 - nu)) delta_n = 0.7286 delta_n for mu = 0.6.
TEST(ContactLaw, MindlinCheckValues) {
  EXPECT_NEAR(phys::slip_ratio(0.6), 0.7286, 5e-5);
  const double delta = 40e-6, mu = 0.6;
  const PairConstants c = constants(0, 0, mu);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  const struct {
    double x, ratio;
  } rows[] = {{0.25, 0.350}, {0.5, 0.646}, {0.75, 0.875}, {1.0, 1.000}};
  LawHertzMindlin law;
  for (const auto& row : rows) {
    double h[3] = {0.0, row.x * dt_max, 0.0}; // delta_t along +y; u = 0 adds nothing
    const ContactResult r = law.evaluate(c, kinematics(0, 0, delta), h, kDt);
    const double ft = -r.force_i.y(); // opposes delta_t
    // The check values are printed to three decimals: half a unit is as tight as they allow.
    EXPECT_NEAR(ft / (mu * f_cn), row.ratio, 5e-4) << "x = " << row.x;
    EXPECT_NEAR(ft / (mu * f_cn), 1.0 - std::pow(1.0 - row.x, 1.5), 1e-12) << "x = " << row.x;
    EXPECT_EQ(r.force_i.z(), 0.0);
    EXPECT_NEAR(-r.force_i.x(), f_cn, 1e-13 * f_cn) << "normal part unchanged";
  }
}

// Initial tangential stiffness k_t0 = 8 G* a = 2 (1 - nu)/(2 - nu) k_n = 0.8235 k_n (mu cancels).
TEST(ContactLaw, MindlinInitialStiffness) {
  const double delta = 40e-6;
  for (double mu : {0.3, 0.6}) {
    const PairConstants c = constants(0, 0, mu);
    const double dt_max = phys::slip_ratio(mu) * delta;
    const double small = 1e-7 * dt_max;
    double h[3] = {0.0, 0.0, small};
    const ContactResult r = LawHertzMindlin{}.evaluate(c, kinematics(0, 0, delta), h, kDt);
    const double kt = -r.force_i.z() / small;
    const double kn = 2.0 * phys::e_star() * std::sqrt(c.r_eff * delta);
    // The secant over x = 1e-7 is below the tangent by x/4 = 2.5e-8 (relative; 1 - (1 - x)^1.5 =
    // 1.5 x (1 - x/4 + ...)). Bound 5e-8 (was 1e-6). 0.8235 is printed to four digits.
    EXPECT_NEAR(kt / kn, 2.0 * (1 - phys::kNu) / (2 - phys::kNu), 5e-8) << "mu = " << mu;
    EXPECT_NEAR(kt / kn, 0.8235, 5e-5);
    EXPECT_NEAR(kt, 8.0 * phys::g_star() * std::sqrt(c.r_eff * delta), 5e-8 * kt);
  }
}

// Accumulation delta_t += u_t dt and the damping F_dt = -c_t sqrt(6 mu m* F_cn sqrt(1-x)/dtmax)
// u_t.
TEST(ContactLaw, MindlinAccumulationAndDamping) {
  const double delta = 40e-6, mu = 0.6, ct = 0.3, dt = 1e-5;
  const PairConstants c = constants(0, 0, mu, 0.3, ct);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(0.3, 0.2, 0.0); // normal part 0.3 is ignored by the tangential law; u_t = 0.2 y
  double h[3] = {0.0, 0.4 * dt_max, 0.0};
  const ContactResult r = LawHertzMindlin{}.evaluate(c, k, h, dt);
  const double d1 = 0.4 * dt_max + 0.2 * dt; // new history
  EXPECT_NEAR(h[1], d1, 1e-15);
  EXPECT_EQ(h[0], 0.0);
  const double x = d1 / dt_max;
  const double f_el = mu * f_cn * (1.0 - std::pow(1.0 - x, 1.5));
  const double f_d = ct * std::sqrt(6.0 * mu * c.m_eff * f_cn * std::sqrt(1.0 - x) / dt_max) * 0.2;
  ASSERT_LT(f_el + f_d, mu * f_cn) << "choose a case below the safety clip";
  EXPECT_NEAR(-r.force_i.y(), f_el + f_d, 1e-12 * f_cn);
  // The damping is c_t times critical for the tangent stiffness: 2 sqrt(m* k_t).
  const double kt = 1.5 * mu * f_cn * std::sqrt(1.0 - x) / dt_max;
  EXPECT_NEAR(f_d, ct * 2.0 * std::sqrt(c.m_eff * kt) * 0.2, 1e-12 * f_d);
}

// Sliding: |delta_t| >= delta_t,max gives the Coulomb force mu F_cn, no damping, and the history is
// truncated to delta_t,max; a reversal then unloads at once (physics.md 1.4, rule 2).
TEST(ContactLaw, MindlinSlidingTruncationAndReversal) {
  const double delta = 40e-6, mu = 0.6, dt = 1e-6;
  const PairConstants c = constants(0, 0, mu);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(0, 0.5, 0); // sliding on: damping would add to the force if it were not switched off
  double h[3] = {0.0, 2.0 * dt_max, 0.0};
  ContactResult r = LawHertzMindlin{}.evaluate(c, k, h, dt);
  EXPECT_NEAR(-r.force_i.y(), mu * f_cn, 1e-13 * f_cn);
  EXPECT_NEAR(h[1], dt_max, 1e-15 * dt_max) << "truncated to delta_t,max";
  // Reverse the slip by 10 % of delta_t,max in one step: F = mu F_cn (1 - (1 - 0.9)^1.5) minus
  // the damping, which now opposes the reversed slip.
  k.u = Vec3(0, -0.1 * dt_max / dt, 0);
  r = LawHertzMindlin{}.evaluate(c, k, h, dt);
  const double x = 0.9;
  const double f_el = mu * f_cn * (1.0 - std::pow(1.0 - x, 1.5));
  const double f_d =
      0.3 * std::sqrt(6.0 * mu * c.m_eff * f_cn * std::sqrt(1.0 - x) / dt_max) * k.u.y();
  EXPECT_NEAR(h[1], 0.9 * dt_max, 1e-12 * dt_max);
  EXPECT_NEAR(-r.force_i.y(), std::min(f_el + f_d, mu * f_cn), 1e-12 * f_cn);
  EXPECT_LT(-r.force_i.y(), 0.7 * mu * f_cn) << "unloads at once after the reversal";
}

// Normal unloading: delta_t,max shrinks with delta_n, so a stored delta_t can exceed it; the
// contact then slides at mu F_cn(new) and is truncated to the new limit (physics.md 1.4, rule 3).
TEST(ContactLaw, MindlinNormalUnloadingSlides) {
  const double d1 = 40e-6, d2 = 20e-6, mu = 0.6;
  const PairConstants c = constants(0, 0, mu);
  double h[3] = {0.0, 0.8 * phys::slip_ratio(mu) * d1, 0.0};
  const ContactResult r = LawHertzMindlin{}.evaluate(c, kinematics(0, 0, d2), h, kDt);
  const double f2 = phys::hertz_force(c.r_eff, d2);
  EXPECT_NEAR(-r.force_i.y(), mu * f2, 1e-13 * f2);
  EXPECT_NEAR(h[1], phys::slip_ratio(mu) * d2, 1e-15);
}

// The stored delta_t is projected onto the current tangent plane (optionally rescaled back to
// its length) before the increment (physics.md 1.4, rule 1).
TEST(ContactLaw, MindlinHistoryProjection) {
  const double delta = 40e-6, mu = 0.6;
  const PairConstants c = constants(0, 0, mu);
  const double dt_max = phys::slip_ratio(mu) * delta;
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  // History (0.3, 0.4, 0) dt_max: its part along n = x is dropped.
  for (bool rescale : {false, true}) {
    double h[3] = {0.3 * dt_max, 0.4 * dt_max, 0.0};
    LawHertzMindlin law;
    law.options.rescale_history = rescale;
    const ContactResult r = law.evaluate(c, kinematics(0, 0, delta), h, kDt);
    const double len = rescale ? 0.5 : 0.4;
    EXPECT_NEAR(h[0], 0.0, 1e-20);
    EXPECT_NEAR(h[1], len * dt_max, 1e-15);
    EXPECT_NEAR(-r.force_i.y(), mu * f_cn * (1 - std::pow(1 - len, 1.5)), 1e-12 * f_cn);
    EXPECT_NEAR(r.force_i.x(), -f_cn, 1e-13 * f_cn);
  }
}

// Safety clip (physics.md 1.4, rule 6): elastic + damping never exceeds mu F_cn.
TEST(ContactLaw, MindlinSafetyClip) {
  const double delta = 40e-6, mu = 0.6;
  const PairConstants c = constants(0, 0, mu, 0.3, 0.3);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(0, 0, 50.0); // huge slip rate, tiny dt: stays elastic, damping dominates
  double h[3] = {0.0, 0.0, 0.9 * phys::slip_ratio(mu) * delta};
  const ContactResult r = LawHertzMindlin{}.evaluate(c, k, h, 1e-12);
  EXPECT_NEAR(r.force_i.tail<2>().norm(), mu * f_cn, 1e-12 * f_cn);
}

// With the clamp on, a separating contact has zero total normal force, but the Coulomb cap uses
// the elastic force F_cn (FrictionNormal::Elastic, physics.md 1.4 and 8.2); with the clamped option
// the cap (and so the friction) is zero.
TEST(ContactLaw, CoulombCapUsesElasticNormalForce) {
  const double delta = 30e-6, mu = 0.6;
  const PairConstants c = constants(0, 0, mu, 0.3);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(-5.0, 1.0, 0.0); // separating fast, sliding along +y
  LawDampedMindlin elastic;
  elastic.options.clamp_normal = true;
  double h[3] = {0, 0, 0};
  ContactResult r = elastic.evaluate(c, k, h, 1e-5);
  EXPECT_EQ(r.force_i.x(), 0.0) << "clamped total normal force";
  EXPECT_NEAR(-r.force_i.y(), mu * f_cn, 1e-13 * f_cn) << "cap from F_cn";
  LawDampedMindlin clamped = elastic;
  clamped.options.friction_uses_clamped = true;
  double h2[3] = {0, 0, 0};
  r = clamped.evaluate(c, k, h2, 1e-5);
  EXPECT_EQ(r.force_i.y(), 0.0) << "cap from the clamped F_n = 0";
}

// --- friction_normal = "clamped" (issue 11, bugs 1 and 2) --------------------------------------

// The Coulomb limit from max(F_n, 0) must not change the Mindlin spring: approaching (F_n > F_cn),
// the spring force at x = delta_t/delta_t,max is mu F_cn (1 - (1 - x)^1.5) and the initial
// stiffness is 8 G* a, as with the elastic choice; the damping is c_t 2 sqrt(m* k_t) with k_t from
// F_cn. Before the fix the spring scaled with F_n (k_t * F_n / F_cn).
TEST(ContactLaw, ClampedFrictionKeepsMindlinSpringOnElasticForce) {
  const double delta = 30e-6, mu = 0.6, ct = 0.3, dt = 1e-6;
  const PairConstants c = constants(0, 0, mu, 0.3, ct);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  const double kn = 2.0 * phys::e_star() * std::sqrt(c.r_eff * delta);
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(1.0, 0.0, 0.0); // approaching at 1 m/s: F_n = F_cn + F_dn well above F_cn
  LawDampedMindlin law;
  law.options.friction_uses_clamped = true;
  {
    double h[3] = {0, 0, 0};
    const double f_n = -law.evaluate(c, k, h, dt).force_i.x();
    ASSERT_GT(f_n, 2.0 * f_cn) << "the case needs F_n far from F_cn";
  }
  for (double x : {0.25, 0.5, 0.75}) {
    double h[3] = {0.0, x * dt_max, 0.0};
    const ContactResult r = law.evaluate(c, k, h, dt);
    EXPECT_NEAR(-r.force_i.y(), mu * f_cn * (1.0 - std::pow(1.0 - x, 1.5)), 1e-12 * mu * f_cn)
        << "x = " << x;
    EXPECT_EQ(h[1], x * dt_max) << "sticking: the history is kept";
  }
  // Initial stiffness 8 G* a = 0.8235 k_n whatever F_n.
  {
    const double small = 1e-7 * dt_max;
    double h[3] = {0.0, 0.0, small};
    const ContactResult r = law.evaluate(c, k, h, dt);
    EXPECT_NEAR(-r.force_i.z() / small / kn, 2.0 * (1 - phys::kNu) / (2 - phys::kNu), 1e-6);
  }
  // Tangent-stiffness damping from F_cn.
  {
    ContactKinematics kd = k;
    kd.u = Vec3(1.0, 0.2, 0.0);
    double h[3] = {0.0, 0.4 * dt_max, 0.0};
    const ContactResult r = law.evaluate(c, kd, h, dt);
    const double x = (0.4 * dt_max + 0.2 * dt) / dt_max;
    const double kt = 1.5 * mu * f_cn * std::sqrt(1.0 - x) / dt_max;
    const double f_el = mu * f_cn * (1.0 - std::pow(1.0 - x, 1.5));
    const double f_d = ct * 2.0 * std::sqrt(c.m_eff * kt) * 0.2;
    EXPECT_NEAR(-r.force_i.y(), f_el + f_d, 1e-12 * mu * f_cn);
  }
}

// The same contact gives the same tangential force with either choice while the limit is not
// reached (approaching, x < 1): the choice only moves the Coulomb limit.
TEST(ContactLaw, ClampedFrictionEqualsElasticBelowTheLimit) {
  const double delta = 30e-6, mu = 0.6, dt = 1e-6;
  const PairConstants c = constants(1, 0, mu);
  const double dt_max = phys::slip_ratio(mu) * delta;
  ContactKinematics k = kinematics(1, 0, delta);
  k.u = Vec3(0.5, 0.05, -0.03);
  LawDampedMindlin elastic, clamped;
  clamped.options.friction_uses_clamped = true;
  double h1[3] = {0.0, 0.3 * dt_max, 0.2 * dt_max}, h2[3] = {0.0, 0.3 * dt_max, 0.2 * dt_max};
  const ContactResult a = elastic.evaluate(c, k, h1, dt);
  const ContactResult b = clamped.evaluate(c, k, h2, dt);
  EXPECT_TRUE(phys::same_bits(a.force_i, b.force_i));
  EXPECT_TRUE(phys::same_bits(a.torque_i, b.torque_i));
  EXPECT_EQ(h1[1], h2[1]);
  EXPECT_EQ(h1[2], h2[2]);
}

// Separating (0 < F_n < F_cn): the spring would exceed mu F_n, so the contact slides at mu F_n
// and the history is truncated to x_c with 1 - (1 - x_c)^1.5 = F_n / F_cn; a reversal then
// unloads at once. Before the fix the force was mu F_n (1 - (1 - x)^1.5) and nothing slid.
TEST(ContactLaw, ClampedFrictionSlidesAtTheTotalNormalForce) {
  const double delta = 30e-6, mu = 0.6, cn = 0.3, dt = 1e-6;
  const PairConstants c = constants(0, 0, mu, cn, 0.0); // ct = 0: the spring alone
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  const double kn = 2.0 * phys::e_star() * std::sqrt(c.r_eff * delta);
  const double damp = cn * 2.0 * std::sqrt(c.m_eff * kn); // F_dn = damp u_n
  const double u_n = -0.5 * f_cn / damp;                  // F_n = F_cn / 2
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(u_n, 0.0, 0.0);
  LawDampedMindlin law;
  law.options.friction_uses_clamped = true;
  double h[3] = {0.0, 0.75 * dt_max, 0.0}; // spring 0.875 mu F_cn > mu F_n = 0.5 mu F_cn
  ContactResult r = law.evaluate(c, k, h, dt);
  const double f_n = -r.force_i.x();
  ASSERT_NEAR(f_n, 0.5 * f_cn, 1e-9 * f_cn);
  EXPECT_NEAR(-r.force_i.y(), mu * f_n, 1e-12 * mu * f_cn) << "Coulomb force mu F_n";
  const double x_c = 1.0 - std::pow(1.0 - f_n / f_cn, 2.0 / 3.0);
  EXPECT_NEAR(h[1], x_c * dt_max, 1e-12 * dt_max) << "truncated where the spring is mu F_n";
  // The truncated spring gives exactly the limit: the next step without slip sticks there.
  double h2[3] = {h[0], h[1], h[2]};
  r = law.evaluate(c, k, h2, dt);
  EXPECT_NEAR(-r.force_i.y(), mu * f_n, 1e-9 * mu * f_cn);
  // Reverse the slip by 10 % of delta_t,max: the force falls below the limit at once.
  ContactKinematics back = k;
  back.u = Vec3(u_n, -0.1 * dt_max / dt, 0.0);
  double h3[3] = {h[0], h[1], h[2]};
  r = law.evaluate(c, back, h3, dt);
  EXPECT_NEAR(h3[1], (x_c - 0.1) * dt_max, 1e-12 * dt_max);
  EXPECT_LT(-r.force_i.y(), 0.8 * mu * f_n) << "unloads at once after the reversal";
  EXPECT_GT(-r.force_i.y(), 0.0);
}

// F_n < 0 (clamp_normal = false, separating fast): no friction at all, for a sliding and for a
// sticking history, and the history is cleared; the rolling torque (on F_cn) still opposes the
// relative rolling. Before the fix mu F_n < 0 pushed i along its slip (driving it) and the
// rolling torque mu_r F_n drove the spin.
TEST(ContactLaw, ClampedFrictionNeverDrivenByTensileNormalForce) {
  const double delta = 30e-6, mu = 0.6, dt = 1e-6;
  const double mu_r = 0.025 * 4.0 * phys::r_star(0, 0);
  const PairConstants c = constants(0, 0, mu, 0.3, 0.3, 8, mu_r);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double dt_max = phys::slip_ratio(mu) * delta;
  LawDampedMindlinRolling law;
  law.options.clamp_normal = false;
  law.options.friction_uses_clamped = true;
  for (double x : {0.3, 1.5}) { // sticking history, sliding history
    ContactKinematics k = kinematics(0, 0, delta);
    k.u = Vec3(-5.0, 0.2, 0.0); // F_n < 0; slipping along +y
    k.w_rel = Vec3(0.0, 0.0, 40.0);
    double h[3] = {0.0, x * dt_max, 0.0};
    const ContactResult r = law.evaluate(c, k, h, dt);
    ASSERT_GT(r.force_i.x(), 0.0) << "attractive total normal force (on i along +n)";
    EXPECT_EQ(r.force_i.y(), 0.0) << "x = " << x;
    EXPECT_EQ(r.force_i.z(), 0.0) << "x = " << x;
    EXPECT_EQ(h[1], 0.0) << "no Coulomb limit, no stored spring";
    EXPECT_NEAR(r.torque_i.z(), -mu_r * f_cn, 1e-12 * mu_r * f_cn)
        << "rolling torque on F_cn, opposing w_rel";
    EXPECT_NEAR(r.torque_i.x(), 0.0, 1e-30);
    EXPECT_NEAR(r.torque_i.y(), 0.0, 1e-30);
  }
}

// The rolling torque uses F_cn with either choice (approaching, F_n > F_cn): mu_r F_cn.
TEST(ContactLaw, ClampedFrictionRollingTorqueOnElasticForce) {
  const double delta = 30e-6, dt = 1e-6;
  const double mu_r = 0.025 * 4.0 * phys::r_star(1, 0);
  const PairConstants c = constants(1, 0, 0.6, 0.3, 0.3, 8, mu_r);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  ContactKinematics k = kinematics(1, 0, delta);
  k.u = Vec3(1.0, 0.0, 0.0);
  k.w_rel = Vec3(0.0, 30.0, 0.0);
  LawDampedMindlinRolling law;
  law.options.friction_uses_clamped = true;
  double h[3] = {0, 0, 0};
  const ContactResult r = law.evaluate(c, k, h, dt);
  ASSERT_GT(-r.force_i.x(), 2.0 * f_cn);
  EXPECT_NEAR(r.torque_i.y(), -mu_r * f_cn, 1e-13 * mu_r * f_cn);
}

// T_i = r_i x F_t with r_i = +R_i' n and T_j = r_j x (-F_t) with r_j = -R_j' n, so
// T_j = (R_j'/R_i') T_i (physics.md 1.5).
TEST(ContactLaw, TangentialTorques) {
  const double delta = 40e-6, mu = 0.6;
  const PairConstants c = constants(1, 0, mu);
  ContactKinematics k = kinematics(1, 0, delta);
  double h[3] = {0.0, 0.5 * phys::slip_ratio(mu) * delta, 0.0};
  const ContactResult r = LawHertzMindlin{}.evaluate(c, k, h, kDt);
  const Vec3 ft(0, r.force_i.y(), r.force_i.z());
  const Vec3 ti = (k.arm_i * k.n).cross(ft);
  const Vec3 tj = (-k.arm_j * k.n).cross(-ft);
  EXPECT_NEAR((r.torque_i - ti).norm(), 0.0, 1e-14 * ti.norm());
  EXPECT_NEAR((r.torque_j - tj).norm(), 0.0, 1e-14 * ti.norm());
  EXPECT_NEAR(r.torque_j.z() / r.torque_i.z(), k.arm_j / k.arm_i, 1e-14);
  // Both torques reduce the slip: delta_t along +y (i slipped +y relative to j) gives F_t on i
  // along -y and T_i, T_j along -z; a spin change d(omega_z) < 0 of either body changes u by
  // R' d(omega) x n = R' d(omega_z) y, i.e. towards -y.
  EXPECT_LT(ft.y(), 0.0);
  EXPECT_NEAR(r.torque_i.z(), k.arm_i * ft.y(), 1e-14 * std::abs(ft.y()));
  EXPECT_LT(r.torque_j.z(), 0.0);
}

// --- rolling -----------------------------------------------------------------------------------

// M_r,i = -mu_r F_cn w_hat_t (w = omega_i - omega_j, twisting part removed), M_r,j = -M_r,i,
// capped at |w_t| I_eff / (dt n_roll) (physics.md 1.5).
TEST(ContactLaw, RollingTorqueAndCap) {
  const double delta = 40e-6, mu_r = 0.025 * 4.0 * phys::r_star(1, 0);
  const PairConstants c = constants(1, 0, 0.6, 0.3, 0.3, 8, mu_r);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double i_eff = 1.0 / (1.0 / phys::inertia(1) + 1.0 / phys::inertia(0));
  const double dt = 1e-5;
  LawHertzMindlinRolling law;
  // Fast relative rolling about y, plus twist about n = x: full torque, opposing the rolling part.
  {
    ContactKinematics k = kinematics(1, 0, delta);
    k.w_rel = Vec3(7.0, 30.0, 0.0);
    double h[3] = {0, 0, 0};
    const ContactResult r = law.evaluate(c, k, h, dt);
    EXPECT_NEAR(r.torque_i.y(), -mu_r * f_cn, 1e-13 * mu_r * f_cn);
    EXPECT_EQ(r.torque_i.x(), 0.0) << "twisting part removed";
    EXPECT_NEAR((r.torque_j + r.torque_i).norm(), 0.0, 1e-20) << "M_r,j = -M_r,i";
  }
  // Slow rolling: the cap |w_t| I_eff / dt stops the torque from reversing w in one step.
  {
    ContactKinematics k = kinematics(1, 0, delta);
    const double w = 1e-4;
    ASSERT_LT(w * i_eff / dt, mu_r * f_cn);
    k.w_rel = Vec3(0.0, 0.0, -w);
    double h[3] = {0, 0, 0};
    const ContactResult r = law.evaluate(c, k, h, dt);
    EXPECT_NEAR(r.torque_i.z(), w * i_eff / dt, 1e-12 * w * i_eff / dt);
    k.n_roll = 3; // three rolling contacts share the cap
    const ContactResult r3 = law.evaluate(c, k, h, dt);
    EXPECT_NEAR(r3.torque_i.z(), w * i_eff / (3.0 * dt), 1e-12 * w * i_eff / dt);
  }
  // Pure twist: no rolling torque. No spin: no torque.
  {
    ContactKinematics k = kinematics(1, 0, delta);
    k.w_rel = Vec3(50.0, 0, 0);
    double h[3] = {0, 0, 0};
    EXPECT_EQ(law.evaluate(c, k, h, dt).torque_i.norm(), 0.0);
    k.w_rel = Vec3::Zero();
    EXPECT_EQ(law.evaluate(c, k, h, dt).torque_i.norm(), 0.0);
  }
}

// --- linear history spring (contact.tangential = "linear") --------------------------------------

// The linear law's constants: damp_t = 2 c_t sqrt(m*), so gamma_t = damp_t sqrt(k_t) is c_t times
// critical for k_t (materials.hpp).
PairConstants linear_constants(int a, int b, double mu = 0.6, double ct = 0.3, double mu_r = 0.0) {
  PairConstants c = constants(a, b, mu, 0.3, ct, 8, mu_r);
  c.damp_t = 2.0 * ct * std::sqrt(c.m_eff);
  return c;
}

// Below the cap: F_t = -k_t delta_t - 2 c_t sqrt(m* k_t) u_t with k_t = 8 G* sqrt(R* delta_n),
// after delta_t += u_t dt (LAMMPS and LIGGGHTS linear_history / tangential_history).
TEST(ContactLaw, LinearSpringBelowTheCap) {
  const double delta = 40e-6, mu = 0.6, ct = 0.3, dt = 1e-5;
  const PairConstants c = linear_constants(0, 0, mu, ct);
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(0.3, 0.2, 0.0); // the normal part 0.3 is not tangential
  double h[3] = {0.0, 1e-6, 0.0};
  const ContactResult r = LawHertzLinear{}.evaluate(c, k, h, dt);
  const double kt = 8.0 * phys::g_star() * std::sqrt(phys::r_star(0, 0) * delta);
  const double d1 = 1e-6 + 0.2 * dt;
  EXPECT_NEAR(h[1], d1, 1e-18);
  EXPECT_EQ(h[0], 0.0);
  const double f = kt * d1 + 2.0 * ct * std::sqrt(c.m_eff * kt) * 0.2;
  ASSERT_LT(f, mu * phys::hertz_force(c.r_eff, delta)) << "choose a case below the cap";
  EXPECT_NEAR(-r.force_i.y(), f, 1e-12 * f);
  EXPECT_EQ(r.force_i.z(), 0.0);
}

// Its stiffness is Mindlin's at delta_t = 0: for a small displacement both laws give the same
// force (to the Mindlin curvature, 1/4 of x = |delta_t| / delta_t,max relative).
TEST(ContactLaw, LinearSpringIsMindlinsNoSlipStiffness) {
  const double delta = 40e-6, mu = 0.6;
  const double x = 1e-4, d = x * phys::slip_ratio(mu) * delta;
  double h_lin[3] = {0.0, d, 0.0}, h_min[3] = {0.0, d, 0.0};
  const ContactKinematics k = kinematics(1, 0, delta);
  const double f_lin =
      LawHertzLinear{}.evaluate(linear_constants(1, 0, mu), k, h_lin, kDt).force_i.y();
  const double f_min = LawHertzMindlin{}.evaluate(constants(1, 0, mu), k, h_min, kDt).force_i.y();
  EXPECT_NEAR(f_min / f_lin, 1.0 - 0.25 * x, 1e-6);
}

// At the cap the force is mu F_cn along the trial force, and the history becomes the displacement
// whose spring and damping give exactly that force: -k_t delta_t - gamma_t u_t = F_t. There is no
// slip limit: with the friction option it caps at mu max(F_n, 0).
TEST(ContactLaw, LinearSpringCapAndHistory) {
  const double delta = 40e-6, mu = 0.6, ct = 0.3, dt = 1e-5;
  const PairConstants c = linear_constants(0, 0, mu, ct);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  const double kt = 8.0 * phys::g_star() * std::sqrt(phys::r_star(0, 0) * delta);
  const double gamma = 2.0 * ct * std::sqrt(c.m_eff * kt);
  ContactKinematics k = kinematics(0, 0, delta);
  k.u = Vec3(0.0, 0.5, -0.1);
  double h[3] = {0.0, 1e-4, 2e-5}; // spring force k_t |h| far above mu F_cn
  const ContactResult r = LawHertzLinear{}.evaluate(c, k, h, dt);
  const Vec3 f(0.0, r.force_i.y(), r.force_i.z()); // the tangential part (n = x)
  EXPECT_NEAR(f.norm(), mu * f_cn, 1e-13 * f_cn);
  const Vec3 trial = -kt * Vec3(0.0, 1e-4 + 0.5 * dt, 2e-5 - 0.1 * dt) - gamma * k.u;
  EXPECT_NEAR((f.normalized() - trial.normalized()).norm(), 0.0, 1e-13);
  const Vec3 spring = -kt * Vec3(h[0], h[1], h[2]) - gamma * k.u;
  EXPECT_NEAR((spring - f).norm(), 0.0, 1e-12 * f_cn);
  // Unloading: with no tangential motion the next step gives the spring force of that history.
  k.u = Vec3::Zero();
  const Vec3 h_before(h[0], h[1], h[2]);
  const ContactResult r2 = LawHertzLinear{}.evaluate(c, k, h, dt);
  const Vec3 f2(0.0, r2.force_i.y(), r2.force_i.z());
  EXPECT_NEAR((f2 - (-kt) * h_before).norm(), 0.0, 1e-12 * f_cn);
  EXPECT_LT(f2.norm(), mu * f_cn);
}

// --- rolling options ---------------------------------------------------------------------------

// contact.rolling.remove_twist = false: the torque opposes the whole relative rotation, twist
// included; a pure twist about n then meets mu_r F_cn.
TEST(ContactLaw, RollingWithTheTwistKept) {
  const double delta = 40e-6, mu_r = 0.025 * 4.0 * phys::r_star(1, 0), dt = 1e-5;
  const PairConstants c = constants(1, 0, 0.6, 0.3, 0.3, 8, mu_r);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  LawHertzMindlinRolling law;
  law.options.rolling_remove_twist = false;
  ContactKinematics k = kinematics(1, 0, delta);
  k.w_rel = Vec3(50.0, 0.0, 0.0); // about n = x
  double h[3] = {0, 0, 0};
  const ContactResult twist = law.evaluate(c, k, h, dt);
  EXPECT_NEAR(twist.torque_i.x(), -mu_r * f_cn, 1e-13 * mu_r * f_cn);
  k.w_rel = Vec3(30.0, 40.0, 0.0);
  const ContactResult both = law.evaluate(c, k, h, dt);
  EXPECT_NEAR(both.torque_i.x(), -0.6 * mu_r * f_cn, 1e-13 * mu_r * f_cn);
  EXPECT_NEAR(both.torque_i.y(), -0.8 * mu_r * f_cn, 1e-13 * mu_r * f_cn);
}

// contact.rolling.normal_force = "clamped": the torque is mu_r max(F_n, 0). Separating (F_n below
// F_cn), it is mu_r F_n; with F_n < 0 (no clamp) there is none.
TEST(ContactLaw, RollingTorqueFromTheTotalNormalForce) {
  const double delta = 30e-6, dt = 1e-6;
  const double mu_r = 0.025 * 4.0 * phys::r_star(0, 0);
  const PairConstants c = constants(0, 0, 0.6, 0.3, 0.3, 8, mu_r);
  const double f_cn = phys::hertz_force(c.r_eff, delta);
  LawDampedMindlinRolling law;
  law.options.clamp_normal = false;
  law.options.rolling_uses_clamped = true;
  for (double u_n : {-0.2, -5.0}) {
    ContactKinematics k = kinematics(0, 0, delta);
    k.u = Vec3(u_n, 0.0, 0.0); // n = x: separating
    k.w_rel = Vec3(0.0, 0.0, 40.0);
    double h[3] = {0, 0, 0};
    const ContactResult r = law.evaluate(c, k, h, dt);
    const double f_n = f_cn + c.damp_n * std::pow(delta, 0.25) * u_n;
    ASSERT_LT(f_n, f_cn);
    EXPECT_NEAR(-r.force_i.x(), f_n, 1e-12 * f_cn);
    EXPECT_NEAR(r.torque_i.z(), -mu_r * std::max(f_n, 0.0), 1e-12 * mu_r * f_cn) << u_n;
  }
}

// --- material constants ------------------------------------------------------------------------

// The MaterialTable against the section-0 card of physics.md (four printed digits).
TEST(MaterialConstants, MatchSection0Card) {
  Scene s = scenes::paper_scene();
  const MaterialTable m(s);
  // Half a unit of the last printed digit: 5.4945e6 has five digits, 1.30e-4 three.
  auto near_card = [](double got, double card, int digits) {
    const double unit = std::pow(10.0, std::floor(std::log10(card)) - (digits - 1));
    return std::abs(got - card) <= 0.5 * unit;
  };
  auto near4 = [&](double got, double card) { return near_card(got, card, 4); };
  EXPECT_TRUE(near_card(m.pair(0, 0).e_eff, 5.4945e6, 5)) << m.pair(0, 0).e_eff;
  EXPECT_TRUE(near_card(m.wall(0).e_eff, 5.4945e6, 5)) << "same-material wall";
  EXPECT_TRUE(near4(m.pair(1, 0).g_eff, 1.131e6)) << m.pair(1, 0).g_eff;
  EXPECT_TRUE(near_card(m.species(1).mass, 5.8905e-5, 5));
  EXPECT_TRUE(near_card(m.species(0).mass, 3.7699e-6, 5));
  EXPECT_TRUE(near_card(m.species(1).inertia, 1.4726e-10, 5));
  EXPECT_TRUE(near_card(m.species(0).inertia, 1.5080e-12, 5));
  EXPECT_TRUE(near_card(m.species(0).rayleigh_time, 5.19e-5, 3)) << m.species(0).rayleigh_time;
  EXPECT_TRUE(near_card(m.species(1).rayleigh_time, 1.30e-4, 3)) << m.species(1).rayleigh_time;
  const struct {
    const PairConstants* c;
    double r, ms;
  } rows[] = {{&m.pair(0, 0), 0.500e-3, 1.885e-6},  {&m.pair(1, 1), 1.250e-3, 2.945e-5},
              {&m.pair(1, 0), 0.7143e-3, 3.543e-6}, {&m.pair(0, 1), 0.7143e-3, 3.543e-6},
              {&m.wall(0), 1.000e-3, 3.770e-6},     {&m.wall(1), 2.500e-3, 5.890e-5}};
  for (const auto& row : rows) {
    EXPECT_TRUE(near4(row.c->r_eff, row.r)) << row.c->r_eff << " vs " << row.r;
    EXPECT_TRUE(near4(row.c->m_eff, row.ms)) << row.c->m_eff << " vs " << row.ms;
    EXPECT_NEAR(row.c->slip_ratio, 0.7286, 5e-5) << "delta_t,max / delta_n at mu = 0.6";
    EXPECT_NEAR(row.c->hertz_k, 4.0 / 3.0 * phys::e_star() * std::sqrt(row.c->r_eff),
                1e-12 * row.c->hertz_k);
    EXPECT_NEAR(row.c->damp_n,
                0.3 * std::sqrt(8.0 * row.c->m_eff * phys::e_star() * std::sqrt(row.c->r_eff)),
                1e-12 * row.c->damp_n);
    // Tangential damping: F_dt = c_t sqrt(6 mu m* F_cn sqrt(1 - x) / delta_t,max) u_t (physics.md
    // 1.4), so the constant part is c_t sqrt(6 mu m*) with c_t = 0.3, mu = 0.6, and m* from the
    // card (not from the table).
    EXPECT_NEAR(row.c->damp_t, 0.3 * std::sqrt(6.0 * 0.6 * row.ms), 5e-4 * row.c->damp_t)
        << "damp_t";
    EXPECT_NEAR(row.c->damp_t, 0.3 * std::sqrt(6.0 * 0.6 * row.c->m_eff), 1e-12 * row.c->damp_t);
  }
  // mu_r = 0.025 d: 0.050 mm (S-S, S-wall), 0.125 mm (L-L, L-wall); mixed pair 0.1 R* = 0.0714 mm
  // (reduced-diameter rule) or 0.0875 mm (mean diameter).
  // Exact in binary up to round-off (0.025 d and 0.025 * 4 R*): 1e-15 relative (was 1e-9
  // absolute, i.e. 2e-5 relative); the mixed pair's printed 0.0714 mm to half a unit.
  EXPECT_NEAR(m.pair(0, 0).rolling_length, 0.050e-3, 1e-15 * 0.050e-3);
  EXPECT_NEAR(m.pair(1, 1).rolling_length, 0.125e-3, 1e-15 * 0.125e-3);
  EXPECT_NEAR(m.pair(1, 0).rolling_length, 0.1 * phys::r_star(1, 0), 1e-15 * 0.0714e-3);
  EXPECT_NEAR(m.pair(1, 0).rolling_length, 0.0714e-3, 0.00005e-3);
  EXPECT_NEAR(m.wall(0).rolling_length, 0.050e-3, 1e-15 * 0.050e-3);
  EXPECT_NEAR(m.wall(1).rolling_length, 0.125e-3, 1e-15 * 0.125e-3);
  s.contact.rolling_pair_rule = RollingPairRule::MeanDiameter;
  EXPECT_NEAR(MaterialTable(s).pair(1, 0).rolling_length, 0.0875e-3, 1e-15 * 0.0875e-3);
  // Rigid wall: E* = E/(1 - nu^2), twice the same-material value (exactly; was 1e-3 of the
  // printed 5.4945e6).
  s.contact.wall_material = WallMaterial::Rigid;
  EXPECT_NEAR(MaterialTable(s).wall(1).e_eff, 2.0 * phys::e_star(), 1e-14 * phys::e_star());
  // The Hertz helpers against the closed forms (round-off) and the table of physics.md 3(a)
  // (S-S at 1 m/s, L-wall at 2 m/s) to half a unit of its last digit (was 1e-3 relative).
  EXPECT_NEAR(MaterialTable::hertz_peak_overlap(m.pair(0, 0), 1.0),
              phys::hertz_delta_max(phys::m_star(0, 0), phys::r_star(0, 0), 1.0), 1e-14 * 46e-6);
  EXPECT_NEAR(MaterialTable::hertz_peak_overlap(m.pair(0, 0), 1.0), 46.04e-6, 0.005e-6);
  EXPECT_NEAR(MaterialTable::hertz_contact_time(m.wall(1), 2.0), 3.388e-4, 0.0005e-4);
}

} // namespace
