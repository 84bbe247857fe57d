// validate_particle_state (the one check of particle state read from checkpoints, snapshots and
// [init] files) and wall_penetration (the [init] wall check).
#include "segdem/io/init_state.hpp"
#include "segdem/io/particle_state.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <vector>

using namespace segdem;

namespace {

struct State {
  std::vector<ParticleId> id{0, 1, 2, 3};
  std::vector<SpeciesIndex> species{0, 1, 0, 1};
  std::vector<Vec3> x{Vec3(0.1, 0.1, 0.1), Vec3(0.2, 0.2, 0.2), Vec3(0.3, 0.3, 0.3),
                      Vec3(0.4, 0.4, 0.4)};
  std::vector<Vec3> v = std::vector<Vec3>(4, Vec3::Zero());
  std::vector<Vec3> w = std::vector<Vec3>(4, Vec3::Zero());
  std::vector<double> radius = std::vector<double>(4, 0.001);
  ParticleStateView view() const {
    return {"run/checkpoint_a.h5", "/particles", id, species, x, v, w, radius, {}, {}, {}};
  }
};

const ParticleStateLimits kLimits{2, Vec3::Zero(), Vec3(1, 1, 1), "the deck has 2 species"};

std::string message(const State& s) {
  try {
    validate_particle_state(s.view(), kLimits);
  } catch (const ParticleStateError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(ParticleState, AcceptsAGoodState) {
  EXPECT_EQ(message(State{}), "");
}

TEST(ParticleState, SpeciesOutOfRangeNamesFileDatasetAndRow) {
  State s;
  s.species[2] = 7;
  EXPECT_EQ(message(s), "'run/checkpoint_a.h5' /particles/species row 2 (id 2): species index 7, "
                        "expected 0 .. 1 (the deck has 2 species)");
}

TEST(ParticleState, DuplicateIdNamesBothRows) {
  State s;
  s.id[3] = 1;
  EXPECT_EQ(message(s), "'run/checkpoint_a.h5' /particles/id row 3 (id 1): duplicate id: row 1 has "
                        "it too");
}

TEST(ParticleState, NonFiniteAndOutOfDomainAndCounts) {
  State s;
  s.v[1].y() = std::numeric_limits<double>::quiet_NaN();
  s.x[3] = Vec3(0.5, 1.0, 0.5); // on the hi face: outside [lo, hi)
  const std::string m = message(s);
  EXPECT_NE(m.find("/particles/velocity row 1 (id 1): not finite"), std::string::npos) << m;
  EXPECT_NE(m.find("(and 1 more bad rows)"), std::string::npos) << m;
  s.v[1].y() = 0;
  EXPECT_NE(message(s).find("/particles/position row 3 (id 3)"), std::string::npos);
  EXPECT_NE(message(s).find("outside the domain box"), std::string::npos);
}

TEST(ParticleState, NegativeIdAndBadRadius) {
  State s;
  s.radius[0] = 0;
  EXPECT_NE(message(s).find("/particles/radius row 0"), std::string::npos);
  s.radius[0] = 0.001;
  s.id[2] = -4;
  EXPECT_NE(message(s).find("/particles/id row 2 (id -4): id -4, expected >= 0"),
            std::string::npos);
}

TEST(WallPenetration, TouchingThroughAndBehind) {
  const WallShape plate = PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0, 0.01};
  const double r = 0.001;
  EXPECT_EQ(wall_penetration(plate, Vec3(0, 0, 0.002), r), 0.0);               // clear
  EXPECT_NEAR(wall_penetration(plate, Vec3(0, 0, 0.0009), r), 0.0001, 1e-15);  // touching
  EXPECT_NEAR(wall_penetration(plate, Vec3(0, 0, -0.0005), r), 0.0015, 1e-15); // half through
  EXPECT_NEAR(wall_penetration(plate, Vec3(0, 0, -0.003), r), 0.004, 1e-15);   // wholly behind
  EXPECT_EQ(wall_penetration(plate, Vec3(0.02, 0, -0.003), r), 0.0);           // beside the disc
  const WallShape tube = CylinderWall{Vec3::Zero(), Vec3::UnitZ(), 0.05, 0.1};
  EXPECT_EQ(wall_penetration(tube, Vec3(0.01, 0, 0.05), r), 0.0);               // inside
  EXPECT_NEAR(wall_penetration(tube, Vec3(0.0495, 0, 0.05), r), 0.0005, 1e-12); // touching
  EXPECT_NEAR(wall_penetration(tube, Vec3(0.06, 0, 0.05), r), 0.011, 1e-12);    // outside
  EXPECT_EQ(wall_penetration(tube, Vec3(0.06, 0, 0.2), r), 0.0);                // above the top
}
