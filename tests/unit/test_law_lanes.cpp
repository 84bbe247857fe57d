// The scalar and the 4-wide (AVX2) pair passes give bitwise the same forces, torques and
// history for every law of the registry and every law option, on contacts drawn to reach every
// branch of the law: sticking, sliding, the safety clip, the Coulomb limit from max(F_n, 0)
// (friction_normal = "clamped") with F_n above, below and under zero, rolling below and at its
// cap (from F_cn or max(F_n, 0), with the twist removed or kept), the linear history spring below
// and at its cap, and a short last batch. Calls the library's own passes (evaluate_pairs_scalar and
// evaluate_pairs_simd4), so the AVX2 translation unit is the one tested.
#include "physics_helpers.hpp"
#include "segdem/contact/law_registry.hpp"
#include "segdem/force_pass.hpp"
#include "segdem/materials.hpp"

#include <cstring>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <vector>

using namespace segdem;

namespace {

// Pairs (2k, 2k+1) of the paper's species, each touching once, with random kinematics and
// history; both passes start from copies of the same history.
struct Batch {
  std::vector<double> x, v, omega, radius;
  std::vector<int> contacts;
  std::vector<std::int32_t> a, b, touching;
  std::vector<std::uint8_t> type;
  std::vector<double> history;
  std::size_t n = 0;
};

Batch make_batch(std::size_t n, unsigned seed, const MaterialTable& m, int width, double dt) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), sym(-1.0, 1.0);
  Batch b;
  b.n = n;
  for (std::size_t k = 0; k < n; ++k) {
    const int sa = static_cast<int>(rng() % 2), sb = static_cast<int>(rng() % 2);
    const double ra = m.species(sa).radius, rb = m.species(sb).radius;
    const double rs = ra * rb / (ra + rb);
    Vec3 n3(sym(rng), sym(rng), sym(rng));
    n3.normalize();
    const double delta = rs * (1e-4 + 0.15 * u01(rng));
    const Vec3 xa(sym(rng) * 0.01, sym(rng) * 0.01, sym(rng) * 0.01);
    const Vec3 xb = xa + (ra + rb - delta) * n3;
    // Speeds up to 6 m/s: approaching and separating fast enough that F_n goes negative.
    const Vec3 va = 3.0 * Vec3(sym(rng), sym(rng), sym(rng));
    const Vec3 vb = 3.0 * Vec3(sym(rng), sym(rng), sym(rng));
    // Spins from tiny (rolling cap) to 300 rad/s.
    const double ws = std::pow(10.0, -5.0 + 7.5 * u01(rng));
    const Vec3 wa = ws * Vec3(sym(rng), sym(rng), sym(rng));
    const Vec3 wb = (k % 3 == 0 ? 0.0 : ws) * Vec3(sym(rng), sym(rng), sym(rng));
    for (const Vec3* p : {&xa, &xb}) b.x.insert(b.x.end(), {p->x(), p->y(), p->z()});
    for (const Vec3* p : {&va, &vb}) b.v.insert(b.v.end(), {p->x(), p->y(), p->z()});
    for (const Vec3* p : {&wa, &wb}) b.omega.insert(b.omega.end(), {p->x(), p->y(), p->z()});
    b.radius.insert(b.radius.end(), {ra, rb});
    b.contacts.insert(b.contacts.end(), {static_cast<int>(rng() % 6), static_cast<int>(rng() % 6)});
    b.a.push_back(static_cast<std::int32_t>(2 * k));
    b.b.push_back(static_cast<std::int32_t>(2 * k + 1));
    b.type.push_back(static_cast<std::uint8_t>(sa * m.n_species() + sb));
    b.touching.push_back(static_cast<std::int32_t>(k));
    // History: none, sticking or beyond the slip limit (up to 2 delta_t,max), partly along n.
    const double dt_max = m.pair(sa, sb).slip_ratio * delta;
    const double len = k % 5 == 0 ? 0.0 : 2.0 * u01(rng) * dt_max;
    Vec3 h(sym(rng), sym(rng), sym(rng));
    h = len * h.normalized() + 1e-3 * dt_max * n3;
    for (int w = 0; w < width; ++w) b.history.push_back(w < 3 ? h[w] : 0.0);
  }
  return b;
}

struct Output {
  std::vector<double> force, torque_a, torque_b, history;
  double max_ratio = 0;
};

Output run(const AnyContactLaw& law, const MaterialTable& m, const Batch& in, double dt,
           bool simd) {
  Output o;
  o.force.assign(3 * in.n, 0.0);
  o.torque_a.assign(3 * in.n, 0.0);
  o.torque_b.assign(3 * in.n, 0.0);
  o.history = in.history;
  PairPassData d{in.x.data(),
                 in.v.data(),
                 in.omega.data(),
                 in.radius.data(),
                 in.contacts.data(),
                 in.a.data(),
                 in.b.data(),
                 in.type.data(),
                 in.touching.data(),
                 0,
                 in.n,
                 &m.pair_type(0),
                 dt,
                 o.history.data(),
                 in.touching.data(), // candidate k is touching contact k, with history slot k
                 in.touching.data(), // and results k
                 o.force.data(),
                 o.torque_a.data(),
                 o.torque_b.data(),
                 3,
                 0.0};
  if (simd) {
    evaluate_pairs_simd4(law, d);
  } else {
    evaluate_pairs_scalar(law, d);
  }
  o.max_ratio = d.max_overlap_ratio;
  return o;
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  // (memcmp on the null data() of an empty vector is undefined, which UBSan reports)
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

TEST(LawLanes, ScalarAndSimd4PassesAgreeBitwise) {
  std::string note;
  if (choose_pair_kernel(true, note) != PairKernel::Simd4) {
    // Not a skip: without the 4-wide pass there is one pass, and it must be the one chosen.
    EXPECT_EQ(choose_pair_kernel(true, note), PairKernel::Scalar) << note;
    EXPECT_FALSE(note.empty()) << "the fallback must say why";
    return;
  }
  const double dt = 1e-5;
  int cases = 0;
  for (NormalModel normal : {NormalModel::Hertz, NormalModel::HertzDamped})
    for (TangentialModel tang :
         {TangentialModel::Off, TangentialModel::Mindlin, TangentialModel::Linear})
      for (RollingModel roll : {RollingModel::Off, RollingModel::ConstantTorque})
        for (bool clamp : {true, false})
          for (FrictionNormal fnorm : {FrictionNormal::Elastic, FrictionNormal::Clamped})
            for (bool rescale : {false, true}) {
              if (roll == RollingModel::ConstantTorque && tang == TangentialModel::Off) continue;
              // The rolling options ride on the friction options' loop variables: the rolling
              // torque from max(F_n, 0) with the clamped Coulomb limit, the twist kept with
              // the rescaled history.
              Scene s = scenes::paper_scene(dt);
              s.contact.normal = normal;
              s.contact.tangential = tang;
              s.contact.rolling = roll;
              s.contact.clamp_normal = clamp;
              s.contact.friction_normal = fnorm;
              s.contact.rescale_history = rescale;
              s.contact.rolling_normal = fnorm;
              s.contact.rolling_remove_twist = !rescale;
              const MaterialTable m(s);
              const AnyContactLaw law = make_contact_law(s.contact);
              const Batch in =
                  make_batch(403, 7u + static_cast<unsigned>(cases), m, history_size(law), dt);
              const Output a = run(law, m, in, dt, false), b = run(law, m, in, dt, true);
              const std::string what =
                  describe(s.contact) + " clamp=" + std::to_string(clamp) +
                  " friction_normal=" + (fnorm == FrictionNormal::Clamped ? "clamped" : "elastic") +
                  " rescale=" + std::to_string(rescale);
              EXPECT_TRUE(same(a.force, b.force)) << what;
              EXPECT_TRUE(same(a.torque_a, b.torque_a)) << what;
              EXPECT_TRUE(same(a.torque_b, b.torque_b)) << what;
              EXPECT_TRUE(same(a.history, b.history)) << what;
              EXPECT_TRUE(phys::same_bits(a.max_ratio, b.max_ratio)) << what;
              for (double f : a.force) ASSERT_TRUE(std::isfinite(f)) << what;
              for (double h : a.history) ASSERT_TRUE(std::isfinite(h)) << what;
              ++cases;
            }
  EXPECT_EQ(cases, 80);
}

} // namespace
