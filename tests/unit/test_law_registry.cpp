// The registry of compiled contact laws: every combination of the deck's models is either built
// or refused with a message that names it and lists the compiled ones. The independent
// expectation is the physics constraint of physics.md 1.5: rolling resistance needs tangential
// friction (its torque is capped by the contact's friction); every other combination is built.
#include "segdem/contact/law_registry.hpp"

#include <gtest/gtest.h>
#include <set>
#include <stdexcept>
#include <string>

using namespace segdem;

namespace {

TEST(LawRegistry, BuildsEveryCombinationExceptRollingWithoutFriction) {
  int built = 0;
  for (NormalModel n : {NormalModel::Hertz, NormalModel::HertzDamped})
    for (TangentialModel t :
         {TangentialModel::Off, TangentialModel::Mindlin, TangentialModel::Linear})
      for (RollingModel r : {RollingModel::Off, RollingModel::ConstantTorque}) {
        ContactSpec spec;
        spec.normal = n;
        spec.tangential = t;
        spec.rolling = r;
        const bool expect = !(r == RollingModel::ConstantTorque && t == TangentialModel::Off);
        EXPECT_EQ(is_compiled_law(spec), expect) << describe(spec);
        if (expect) {
          const AnyContactLaw law = make_contact_law(spec);
          // The built law reads what its models need: friction reads spins, damping velocities.
          const bool friction = t != TangentialModel::Off;
          EXPECT_EQ(ghost_fields(law).omega, friction) << describe(spec);
          EXPECT_EQ(ghost_fields(law).velocity, n == NormalModel::HertzDamped || friction)
              << describe(spec);
          EXPECT_EQ(history_size(law), friction ? 3 : 0) << describe(spec);
          ++built;
          continue;
        }
        try {
          make_contact_law(spec);
          ADD_FAILURE() << describe(spec) << " was built";
        } catch (const std::invalid_argument& e) {
          const std::string msg = e.what();
          EXPECT_NE(msg.find(describe(spec)), std::string::npos) << msg;
          EXPECT_NE(msg.find("rolling friction needs tangential friction"), std::string::npos)
              << msg;
          EXPECT_NE(msg.find("compiled: " + compiled_laws()), std::string::npos) << msg;
        }
      }
  EXPECT_EQ(built, 10);
}

TEST(LawRegistry, ListsEachCompiledLawOnce) {
  std::set<std::string> seen;
  std::string rest = compiled_laws();
  for (std::size_t at; !rest.empty(); rest = at == std::string::npos ? "" : rest.substr(at + 2)) {
    at = rest.find("; ");
    const std::string one = rest.substr(0, at);
    EXPECT_TRUE(seen.insert(one).second) << one << " listed twice";
  }
  EXPECT_EQ(seen.size(), std::variant_size_v<AnyContactLaw>);
  EXPECT_EQ(seen.count("normal=hertz_damped tangential=mindlin rolling=constant_torque"), 1u)
      << "the paper's law (Table 1) must be compiled";
}

} // namespace
