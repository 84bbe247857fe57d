// find_non_finite(): every field of an owned particle, NaN and both infinities, the lowest id
// reported, ghosts ignored, and a finite state passes. Run as one MPI process (the check is
// collective; tests/hostile runs it on 2 ranks through the CLI).
#include "segdem/app/state_check.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <string>
#include <vector>

namespace segdem {
namespace {

Particles finite_particles(int n_owned, int n_ghost) {
  Particles p;
  for (int i = 0; i < n_owned + n_ghost; ++i)
    p.push_back(100 - i, i % 2, 0.001, 1e-6, Vec3(i, 2.0 * i, -i), Vec3(0.5, 0, 1e300),
                Vec3(-1e-300, 0, 3));
  p.n_owned = static_cast<std::size_t>(n_owned);
  return p;
}

std::vector<Vec3>& field(Particles& p, const std::string& name) {
  if (name == "position") return p.x;
  if (name == "velocity") return p.v;
  if (name == "omega") return p.omega;
  if (name == "force") return p.f;
  return p.torque;
}

struct Case {
  std::string field;
  int component;
  double value;
};

class NonFinite : public testing::TestWithParam<Case> {};

TEST_P(NonFinite, IsFoundInEveryFieldAndNamed) {
  const Case& c = GetParam();
  const Comm comm;
  Particles p = finite_particles(5, 2);
  // Particles 2 and 4 (ids 98 and 96) go bad: the lower id, 96, is the one reported.
  field(p, c.field)[2][c.component] = c.value;
  field(p, c.field)[4][c.component] = c.value;
  const auto bad = find_non_finite(p, comm);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->id, 96);
  EXPECT_EQ(bad->species, 0);
  EXPECT_STREQ(bad->field, c.field.c_str());
  EXPECT_EQ(bad->count, 2);
  EXPECT_EQ(bad->rank, 0);
  const std::string text = describe(*bad, {"small", "large"});
  EXPECT_NE(text.find("particle 96 (species 'small', rank 0): non-finite " + c.field),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("2 particles have non-finite values"), std::string::npos) << text;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

INSTANTIATE_TEST_SUITE_P(StateCheck, NonFinite,
                         testing::Values(Case{"position", 0, kNaN}, Case{"position", 2, kInf},
                                         Case{"velocity", 1, -kInf}, Case{"velocity", 2, kNaN},
                                         Case{"omega", 0, kNaN}, Case{"force", 1, kInf},
                                         Case{"force", 2, kNaN}, Case{"torque", 0, -kInf},
                                         Case{"torque", 2, kNaN}),
                         [](const testing::TestParamInfo<Case>& info) {
                           return info.param.field + "_" + std::to_string(info.index);
                         });

TEST(StateCheck, FiniteStateAndBadGhostsPass) {
  const Comm comm;
  Particles p = finite_particles(5, 2);
  EXPECT_FALSE(find_non_finite(p, comm).has_value());
  // Ghosts carry stale forces: never a reason to stop.
  p.f[5] = Vec3(kNaN, kNaN, kNaN);
  p.x[6].x() = kInf;
  EXPECT_FALSE(find_non_finite(p, comm).has_value());
  // The largest finite numbers and subnormals are finite.
  p.x[0] = Vec3(std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(), 0);
  EXPECT_FALSE(find_non_finite(p, comm).has_value());
  Particles empty;
  EXPECT_FALSE(find_non_finite(empty, comm).has_value());
}

TEST(StateCheck, ReportsTheFirstBadFieldOfAParticle) {
  const Comm comm;
  Particles p = finite_particles(3, 0);
  p.torque[1].x() = kNaN;
  p.v[1].y() = kInf;
  const auto bad = find_non_finite(p, comm);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->id, 99);
  EXPECT_STREQ(bad->field, "velocity");
  EXPECT_EQ(bad->count, 1);
}

} // namespace
} // namespace segdem
