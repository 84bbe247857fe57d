// The deck reader: good decks give the Scene they describe (defaults included), every bad deck
// gives a message naming the place, the key, the value and what was expected, --set overrides
// are validated like deck keys, and the resolved deck reads back to the same Scene.
#include "segdem/io/deck.hpp"
#include "segdem/materials.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace segdem {
namespace {

const std::string kDeckDir = SEGDEM_DECK_TEST_DIR;

std::string good(const std::string& name) {
  return kDeckDir + "/good/" + name;
}
std::string bad(const std::string& name) {
  return kDeckDir + "/bad/" + name;
}

// The message of the DeckError that reading the deck throws ("" if it does not throw).
std::string deck_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    read_deck(path, overrides);
  } catch (const DeckError& e) {
    return e.what();
  }
  return {};
}

// ------------------------------------------------------------------------------ good decks

TEST(GoodDeck, HopperGivesItsValuesAndTheDefaults) {
  const Scene s = read_deck(good("hopper.toml"));
  EXPECT_EQ(s.name, "hopper-test");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.domain_lo, Vec3(-0.12, -0.12, -0.01));
  EXPECT_EQ(s.domain_hi, Vec3(0.12, 0.12, 0.45));
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));

  ASSERT_EQ(s.species.size(), 2u);
  EXPECT_EQ(s.species[0].name, "small");
  EXPECT_EQ(s.species[0].diameter, 0.002);
  EXPECT_EQ(s.species[0].density, 900.0); // written as the integer 900
  EXPECT_EQ(s.species[0].youngs_modulus, 1e7);
  EXPECT_EQ(s.species[0].poisson_ratio, 0.3);
  EXPECT_EQ(s.species[0].feed_fraction, 0.5);
  EXPECT_EQ(s.species[1].name, "large");
  EXPECT_EQ(s.species[1].diameter, 0.005);

  const ContactSpec& c = s.contact;
  EXPECT_EQ(c.normal, NormalModel::HertzDamped);
  EXPECT_EQ(c.cn, 0.3);
  EXPECT_EQ(c.damping_root, 8);
  EXPECT_TRUE(c.clamp_normal);
  EXPECT_EQ(c.tangential, TangentialModel::Mindlin);
  EXPECT_EQ(c.ct, 0.3);
  EXPECT_EQ(c.mu_pp, 0.5);
  EXPECT_EQ(c.mu_pw, 0.6);
  EXPECT_FALSE(c.rescale_history);
  EXPECT_EQ(c.friction_normal, FrictionNormal::Elastic);
  EXPECT_EQ(c.wall_material, WallMaterial::SameAsParticles);
  EXPECT_EQ(c.rolling, RollingModel::ConstantTorque);
  EXPECT_EQ(c.rolling_coefficient_pp, 0.05);
  EXPECT_EQ(c.rolling_coefficient_pw, 0.025);
  EXPECT_EQ(c.rolling_pair_rule, RollingPairRule::ReducedDiameter);

  ASSERT_EQ(s.walls.size(), 2u);
  EXPECT_EQ(s.walls[0].name, "hopper");
  const auto& cone = std::get<ConeWall>(s.walls[0].shape);
  EXPECT_EQ(cone.bottom_center, Vec3::Zero());
  EXPECT_EQ(cone.axis, Vec3::UnitZ());
  EXPECT_EQ(cone.bottom_radius, 0.01);
  EXPECT_EQ(cone.top_radius, 0.1);
  EXPECT_EQ(cone.height, 0.1);
  EXPECT_EQ(s.walls[1].name, "wall1");
  const auto& plug = std::get<PlaneWall>(s.walls[1].shape);
  EXPECT_EQ(plug.normal, Vec3::UnitZ()); // [0, 0, 2] normalised
  EXPECT_EQ(plug.inner_radius, 0.0);
  EXPECT_EQ(plug.outer_radius, 0.01);

  const FeedSpec& f = s.feed;
  EXPECT_TRUE(f.enabled);
  EXPECT_EQ(f.shape, InletShape::Circle);
  EXPECT_EQ(f.center, Vec3(0, 0, 0.3));
  EXPECT_EQ(f.diameter, 0.01);
  EXPECT_EQ(f.region_height, 0.05);
  EXPECT_EQ(f.mass_rate, 0.005);
  EXPECT_EQ(f.velocity, Vec3::Zero());
  EXPECT_EQ(f.start_time, 0.0);
  EXPECT_EQ(f.interval, 20 * s.time.dt);
  EXPECT_EQ(f.target_count, 0);
  EXPECT_EQ(f.target_mass, 0.576);
  EXPECT_EQ(f.max_attempts, 2000);
  EXPECT_EQ(f.placement, FeedPlacement::Center);
  EXPECT_EQ(f.order, FeedOrder::LargestFirst);

  EXPECT_FALSE(s.pack.enabled);
  EXPECT_TRUE(s.particles.empty());
  EXPECT_TRUE(s.time.dt_auto);
  EXPECT_EQ(s.time.rayleigh_fraction, 0.2);
  EXPECT_EQ(s.time.duration, 12.0);
  EXPECT_FALSE(s.time.allow_large_dt);
  EXPECT_EQ(s.neighbor.skin, 0.25 * 0.002);
  EXPECT_EQ(s.neighbor.cell_size, 0.0);
  EXPECT_EQ(s.output.progress_interval, 10.0);
  EXPECT_TRUE(s.output.final_state);
  EXPECT_EQ(s.output.snapshot_interval, 0.0);
  EXPECT_FALSE(s.output.snapshot_forces);
  EXPECT_EQ(s.checkpoint.interval, 0.0);
  EXPECT_EQ(s.checkpoint.wall_interval, 0.0);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.source_path, good("hopper.toml"));
}

TEST(GoodDeck, AutoDtIsAFifthOfTheRayleighTimeOfTheSmallSpheres) {
  const Scene s = read_deck(good("hopper.toml"));
  // physics.md 0: t_R = 5.19e-5 s for d = 2 mm, E = 1e7 Pa, nu = 0.3, rho = 900 kg/m^3.
  EXPECT_NEAR(s.time.dt, 1.038e-5, 0.005 * 1.038e-5);
  EXPECT_EQ(s.time.dt, 0.2 * rayleigh_time(s.species[0]));
}

TEST(GoodDeck, BedGivesEveryKeyWrittenAwayFromItsDefault) {
  const Scene s = read_deck(good("bed.toml"));
  EXPECT_EQ(s.name, "bed");
  EXPECT_EQ(s.seed, 123456789u);
  EXPECT_EQ(s.gravity, Vec3(0, -1, -9));
  const ContactSpec& c = s.contact;
  EXPECT_EQ(c.normal, NormalModel::Hertz);
  EXPECT_EQ(c.cn, 0.1);
  EXPECT_EQ(c.damping_root, 6);
  EXPECT_FALSE(c.clamp_normal);
  EXPECT_EQ(c.tangential, TangentialModel::Off);
  EXPECT_EQ(c.ct, 0.2);
  EXPECT_EQ(c.mu_pp, 0.3);
  EXPECT_EQ(c.mu_pw, 0.4);
  EXPECT_TRUE(c.rescale_history);
  EXPECT_EQ(c.friction_normal, FrictionNormal::Clamped);
  EXPECT_EQ(c.wall_material, WallMaterial::Rigid);
  EXPECT_EQ(c.wall_arm, WallArm::RMinusHalfDelta);
  EXPECT_FALSE(wall_arm_is_full_overlap(c)) << "the arm chosen over the rigid walls' R - delta";
  EXPECT_EQ(c.rolling_normal, FrictionNormal::Clamped);
  EXPECT_FALSE(c.rolling_remove_twist);
  EXPECT_EQ(c.rolling, RollingModel::Off);
  EXPECT_EQ(c.rolling_coefficient_pp, 0.01);
  EXPECT_EQ(c.rolling_coefficient_pw, 0.02);
  EXPECT_EQ(c.rolling_pair_rule, RollingPairRule::MeanDiameter);

  const auto& tube = std::get<CylinderWall>(s.walls[0].shape);
  EXPECT_EQ(tube.axis, Vec3::UnitZ());
  EXPECT_EQ(tube.radius, 0.04);
  EXPECT_EQ(tube.height, 0.3);
  const auto& tilted = std::get<PlaneWall>(s.walls[1].shape);
  EXPECT_NEAR((tilted.normal - Vec3(0.3, -0.2, 1.0).normalized()).norm(), 0, 1e-15);
  EXPECT_EQ(tilted.inner_radius, 0.001);
  EXPECT_EQ(tilted.outer_radius, 0.04);

  const FeedSpec& f = s.feed;
  EXPECT_EQ(f.shape, InletShape::Slot);
  EXPECT_EQ(f.length, 0.02);
  EXPECT_EQ(f.width, 0.01);
  EXPECT_EQ(f.velocity, Vec3(0, 0, -0.5));
  EXPECT_EQ(f.start_time, 0.1);
  EXPECT_EQ(f.interval, 0.001);
  EXPECT_EQ(f.target_count, 5000);
  EXPECT_EQ(f.target_mass, 1.5);
  EXPECT_EQ(f.max_attempts, 20);

  EXPECT_TRUE(s.pack.enabled);
  EXPECT_EQ(s.pack.count, 300);
  EXPECT_EQ(s.pack.lo, Vec3(-0.03, -0.03, 0.02));
  EXPECT_EQ(s.pack.hi, Vec3(0.03, 0.03, 0.1));
  EXPECT_EQ(s.pack.max_attempts, 100);
  EXPECT_EQ(s.pack.velocity, Vec3(0, 0, -0.1));

  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles[0].species, 0);
  EXPECT_EQ(s.particles[0].position, Vec3(0, 0, 0.2));
  EXPECT_EQ(s.particles[0].velocity, Vec3(0.1, 0, 0));
  EXPECT_EQ(s.particles[0].omega, Vec3(0, 5, 0));
  EXPECT_EQ(s.particles[1].velocity, Vec3::Zero());

  EXPECT_FALSE(s.time.dt_auto);
  EXPECT_EQ(s.time.dt, 1e-5);
  EXPECT_EQ(s.time.rayleigh_fraction, 0.1);
  EXPECT_EQ(s.time.duration, 2.5);
  EXPECT_TRUE(s.time.allow_large_dt);
  EXPECT_EQ(s.neighbor.skin, 0.001);
  EXPECT_EQ(s.neighbor.cell_size, 0.005);
  EXPECT_EQ(s.output.progress_interval, 30.0);
  EXPECT_FALSE(s.output.final_state);
  EXPECT_EQ(s.output.snapshot_interval, 0.05);
  EXPECT_EQ(s.checkpoint.interval, 0.5);
  EXPECT_EQ(s.checkpoint.wall_interval, 600.0);
}

TEST(GoodDeck, RunNameDefaultsToTheFileStem) {
  const std::string text = "[domain]\nlo = [0, 0, 0]\nhi = [1, 1, 1]\n"
                           "[[species]]\nname = \"a\"\ndiameter = 0.01\ndensity = 1000\n"
                           "youngs_modulus = 1e7\npoisson_ratio = 0.3\nfeed_fraction = 1\n"
                           "[time]\nduration = 1\n";
  const Scene s = parse_deck(text, "decks/my-run.toml");
  EXPECT_EQ(s.name, "my-run");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_FALSE(s.feed.enabled);
  EXPECT_TRUE(s.walls.empty());
}

TEST(GoodDeck, MissingFileIsReportedPlainly) {
  EXPECT_EQ(deck_error("no-such-deck.toml"),
            "cannot open deck 'no-such-deck.toml': No such file or directory");
}

// ------------------------------------------------------------------------------- bad decks

struct BadCase {
  std::string name;                   // test name
  std::string deck;                   // path
  std::vector<std::string> overrides; // --set arguments
  std::vector<std::string> fragments; // each must appear in the message
};

std::vector<BadCase> bad_cases() {
  const auto file = [](const std::string& n, std::vector<std::string> fragments) {
    return BadCase{n, bad(n + ".toml"), {}, std::move(fragments)};
  };
  const auto set = [](const std::string& n, const std::string& o,
                      std::vector<std::string> fragments) {
    return BadCase{n, good("hopper.toml"), {o}, std::move(fragments)};
  };
  const auto sets = [](const std::string& n, const std::string& deck, std::vector<std::string> o,
                       std::vector<std::string> fragments) {
    return BadCase{n, good(deck), std::move(o), std::move(fragments)};
  };
  return {
      file("typo_key", {"typo_key.toml:23:1:", "unknown key 'contact.mu_p'",
                        "(did you mean 'contact.mu_pp'?)"}),
      file("unknown_section",
           {"unknown_section.toml:22:2:", "unknown key 'contct'", "did you mean 'contact'?"}),
      file("key_outside_section",
           {"key_outside_section.toml:2:1:", "unknown key 'seed'", "did you mean 'run.seed'?"}),
      file("wrong_type", {"wrong_type.toml:8:12:", "species[0].diameter = \"2mm\"",
                          "expected a number, diameter > 0", "got a string"}),
      file("wrong_type_bool", {"wrong_type_bool.toml:43:18:", "time.allow_large_dt = \"yes\"",
                               "expected true or false", "got a string"}),
      file("negative_diameter", {"negative_diameter.toml:16:12:", "species[1].diameter = -0.005",
                                 "expected diameter > 0"}),
      file("feed_fraction_above_one",
           {"feed_fraction_above_one.toml:12:17:", "species[0].feed_fraction = 1.5",
            "expected 0 <= feed_fraction <= 1"}),
      file("fractions_sum", {"fractions_sum.toml:20:17:", "species[1].feed_fraction = 0.4",
                             "sum to 0.9", "expected a sum of 1"}),
      file("poisson_half", {"poisson_half.toml:11:17:", "species[0].poisson_ratio = 0.5",
                            "expected 0 <= poisson_ratio < 0.5"}),
      // A missing section has no line of its own: the message names the file only.
      file("missing_time", {"missing_time.toml: missing required section [time]", "duration"}),
      file("missing_duration", {"missing_duration.toml:41:1:",
                                "missing required key 'time.duration'", "expected duration > 0"}),
      file("dt_above_limit", {"dt_above_limit.toml:42:6:", "time.dt = 3e-5", "0.5778 t_R(min)",
                              "expected dt <= 0.5 t_R(min)", "time.allow_large_dt = true"}),
      file("dt_bad_string", {"dt_bad_string.toml:42:6:", "time.dt = \"fast\"",
                             "expected a time step in s (> 0) or \"auto\""}),
      // The registry's compiled laws, named; rolling is on by default.
      file("rolling_without_tangential",
           {"rolling_without_tangential.toml:24:14:", "contact.tangential = \"off\"",
            "tangential=off rolling=constant_torque is not one of the compiled laws",
            "rolling friction needs tangential friction",
            "compiled: normal=hertz tangential=off rolling=off;",
            "normal=hertz_damped tangential=mindlin rolling=constant_torque"}),
      file("unknown_contact_model",
           {"unknown_contact_model.toml:23:10:", "contact.normal = \"hooke\"",
            "expected one of \"hertz_damped\" or \"hertz\""}),
      file("unknown_wall_type", {"unknown_wall_type.toml:27:8:", "wall[0].type = \"sphere\"",
                                 "expected one of \"plane\", \"cone\" or \"cylinder\""}),
      file("wrong_wall_key", {"wrong_wall_key.toml:30:1:",
                              "unknown key 'wall[0].radius' for a cone wall", "top_radius"}),
      file("cone_radii",
           {"cone_radii.toml:30:14:", "wall[0].top_radius = 0.004", "expected top_radius > 0.005"}),
      file("zero_normal",
           {"zero_normal.toml:37:10:", "wall[1].normal = [0, 0, 0]", "expected a non-zero vector"}),
      file("feed_outside_domain",
           {"feed_outside_domain.toml:35:10:", "feed.center = [0.0, 0.0, 0.29]",
            "spans z = 0.29 .. 0.31 m", "expected the feed insertion region inside [domain]"}),
      file("feed_not_enclosed", {"feed_not_enclosed.toml:35:10:", "feed.center = [0.055, 0.0, 0.2]",
                                 "0.055 m from the axis of cone wall 'hopper'", "radius 0.05 m",
                                 "expected the feed centre over the opening"}),
      file("unknown_particle_species",
           {"unknown_particle_species.toml:45:11:", "particle[0].species = \"medium\"",
            "unknown species", "expected one of \"small\" or \"large\""}),
      file("particle_outside_domain",
           {"particle_outside_domain.toml:46:12:", "particle[0].position = [0.0, 0.0, 0.2995]",
            "expected the particle inside [domain]"}),
      // Explicit particles that overlap (or coincide: NaN from the first step) are refused.
      file("particles_coincident",
           {"particles_coincident.toml:51:12:", "particle[1].position = [0.0, 0.0, 0.2]",
            "at the same position as particle[0]", "expected explicit particles not to overlap",
            "allow_overlap = true"}),
      file("particles_overlapping",
           {"particles_overlapping.toml:51:12:", "particle[1].position = [0.001, 0.0, 0.2]",
            "overlaps particle[0]",
            "particles_overlapping.toml:47:12:", "centre distance 0.001 m < sum of radii 0.0035 m",
            "expected explicit particles not to overlap"}),
      file("duplicate_species", {"duplicate_species.toml:15:8:", "species[1].name = \"small\"",
                                 "duplicate species name", "expected unique names"}),
      file("vector_length_two", {"vector_length_two.toml:3:6:", "domain.lo = [-0.06, -0.06]",
                                 "expected an array of 3 numbers", "got 2 elements"}),
      file("cell_size_small", {"cell_size_small.toml:45:13:", "neighbor.cell_size = 0.005",
                               "expected cell_size >= largest diameter + skin", "0.0055 m"}),
      file("skin_zero", {"skin_zero.toml:45:8:", "neighbor.skin = 0.0", "expected skin > 0"}),
      file("feed_no_target",
           {"feed_no_target.toml:33:1:", "[feed]",
            "expected feed.target_count > 0 or feed.target_mass > 0", "got neither"}),
      file("negative_mass_rate",
           {"negative_mass_rate.toml:38:13:", "feed.mass_rate = -0.01", "expected mass_rate > 0"}),
      file("pack_outside_domain",
           {"pack_outside_domain.toml:47:6:", "pack.hi = [0.04, 0.04, 0.35]",
            "spans z = 0.1 .. 0.35 m", "expected the pack box inside [domain]"}),
      file("syntax_error",
           {"syntax_error.toml:4:1:", "TOML syntax error", "expected comma or closing ']'"}),
      set("set_unknown_key", "contact.mu_p=0.4",
          {"--set contact.mu_p=0.4: unknown key 'contact.mu_p' (did you mean 'contact.mu_pp'?)"}),
      set("set_bad_value", "contact.mu_pp=-0.4",
          {"--set contact.mu_pp=-0.4: contact.mu_pp = -0.4: expected 0 <= mu_pp <= 2"}),
      set("set_bad_string", "time.dt=fast",
          {"--set time.dt=fast: time.dt = \"fast\": expected a time step in s (> 0) or \"auto\""}),
      set("set_bad_choice", "contact.rolling.model=offf",
          {"--set contact.rolling.model=offf: contact.rolling.model = \"offf\"",
           "expected one of \"constant_torque\" or \"off\"", "(did you mean \"off\"?)"}),
      set("set_bad_wall_arm", "contact.wall_arm=r_minus_quarter_delta",
          {"contact.wall_arm = \"r_minus_quarter_delta\"",
           "expected one of \"material\", \"r_minus_delta\" or \"r_minus_half_delta\""}),
      set("set_bad_remove_twist", "contact.rolling.remove_twist=2",
          {"contact.rolling.remove_twist = 2", "expected true or false"}),
      set("set_bad_tangential_choice", "contact.tangential=lineer",
          {"contact.tangential = \"lineer\"", "\"mindlin\"", "\"linear\"",
           "(did you mean \"linear\"?)"}),
      set("set_missing_element", "species[2].diameter=0.003",
          {"--set species[2].diameter=0.003: species[2] does not exist",
           "the deck has 2 [[species]] tables"}),
      set("set_wall_key_of_other_type", "wall[0].radius=0.1",
          {"--set wall[0].radius=0.1: unknown key 'wall[0].radius'", "top_radius"}),
      set("set_section", "contact=1", {"--set contact=1: 'contact' is a section"}),
      set("set_no_value", "contact.mu_pp", {"--set contact.mu_pp: expected key=value"}),
      set("set_bad_toml", "domain.lo=[1,2", {"--set domain.lo=[1,2: the value is not valid TOML"}),
      // More steps than a run can do (and than the step counter holds) are a deck error naming
      // the key set, both values and the bound.
      set("set_dt_step_overflow", "time.dt=1e-30",
          {"--set time.dt=1e-30: time.dt = 1e-30", "time.duration / time.dt", "1e-30 s",
           "expected at most 1e+12 steps"}),
      set("set_duration_step_overflow", "time.duration=1e30",
          {"--set time.duration=1e30: time.duration = 1e30", "= 9.629e+34 steps",
           "expected at most 1e+12 steps"}),
      // Attempts are bounded: 1e9 attempts against a blocked inlet kept one event busy for
      // minutes.
      set("set_feed_attempts_huge", "feed.max_attempts=1000000000",
          {"--set feed.max_attempts=1000000000: feed.max_attempts = 1000000000",
           "expected 1 <= max_attempts <= 10000"}),
      // What `run` could not do, or would do to no purpose, `check` refuses (issue 9, 9-10).
      set("set_huge_diameter", "species[0].diameter=1e308",
          {"species[0].diameter = 1e308", "expected a diameter smaller than the domain"}),
      set("set_huge_density", "species[0].density=1e308",
          {"species[0].density = 1e308", "the particle mass is inf kg",
           "expected a diameter, density and Young's modulus whose mass, stiffness and Rayleigh "
           "time are finite"}),
      sets("set_huge_domain", "hopper.toml",
           {"domain.lo=[-1e6,-1e6,-1e6]", "domain.hi=[1e6,1e6,1e6]"},
           {"domain.hi = [1e6,1e6,1e6]", "cells: expected at most 1e+08 cells",
            "shrink [domain] to the vessel"}),
      set("set_feed_after_the_end", "feed.start_time=100",
          {"feed.start_time = 100", "expected start_time < time.duration", "nothing would run",
           "the feed would start after the run ends"}),
      set("set_feed_interval_below_dt", "feed.interval=1e-9",
          {"feed.interval = 1e-9", "expected interval >= time.dt"}),
      set("set_snapshot_below_dt", "output.snapshot_interval=1e-9",
          {"output.snapshot_interval = 1e-9", "expected 0 (no snapshots) or at least time.dt"}),
      sets("set_contact_below_a_step", "hopper.toml",
           {"feed.velocity=[0,0,-1e5]", "time.dt=2.5e-5"},
           {"--set time.dt=2.5e-5: time.dt = 2.5e-5: small-small contacts last 0.5",
            "expected at least 1 step per contact", "estimated impact speed 1e+05 m/s"}),
      sets("set_overlap_beyond_diameter", "hopper.toml",
           {"species[0].youngs_modulus=100", "species[1].youngs_modulus=100"},
           {"species[0].youngs_modulus = 100", "peak overlap of", "times the smaller diameter",
            "expected an overlap below the diameter"}),
      sets("set_pack_beyond_its_box", "bed.toml", {"pack.count=1000000"},
           {"pack.count = 1000000", "of the pack box", "expected at most 0.64"}),
      sets("set_particle_in_a_wall", "bed.toml", {"particle[0].position=[-0.002,0.0,0.0016]"},
           {"particle[0].position = [-0.002,0.0,0.0016]", "m into wall 'tilted'",
            "expected explicit particles clear of the walls", "allow_overlap = true"}),
      sets("set_particle_outside_the_vessel", "bed.toml", {"particle[0].position=[0.045,0.0,0.2]"},
           {"is wholly behind the face of wall 'tube'",
            "expected explicit particles inside the vessel"}),
      // contact.restitution instead of cn (issue 9, 12).
      sets("set_restitution_and_cn", "bed.toml", {"contact.restitution=0.5"},
           {"contact.restitution = 0.5", "expected cn or restitution, not both",
            "contact.cn = 0.1"}),
      sets("set_restitution_undamped", "hopper.toml",
           {"contact.restitution=0.5", "contact.normal=hertz"},
           {"contact.restitution = 0.5", "expected contact.normal = \"hertz_damped\""}),
      set("set_restitution_below_clamped_range", "contact.restitution=0.05",
          {"contact.restitution = 0.05", "the restitution is at least 0.1196 (cn = 1)",
           "or clamp_normal = false"}),
      set("set_short_vector", "domain.lo=[0,0]",
          {"--set domain.lo=[0,0]: domain.lo = [0,0]", "expected an array of 3 numbers",
           "got 2 elements"}),
  };
}

class BadDeck : public testing::TestWithParam<BadCase> {};

TEST_P(BadDeck, MessageNamesPlaceKeyValueAndExpectation) {
  const BadCase& c = GetParam();
  const std::string message = deck_error(c.deck, c.overrides);
  ASSERT_FALSE(message.empty()) << c.deck << " was accepted";
  for (const std::string& fragment : c.fragments)
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "missing \"" << fragment << "\" in:\n  " << message;
}

INSTANTIATE_TEST_SUITE_P(Deck, BadDeck, testing::ValuesIn(bad_cases()),
                         [](const testing::TestParamInfo<BadCase>& info) {
                           return info.param.name;
                         });

TEST(BadDeck, EveryFileInBadHasACase) {
  std::set<std::string> covered;
  for (const BadCase& c : bad_cases())
    if (c.overrides.empty()) covered.insert(std::filesystem::path(c.deck).filename().string());
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDeckDir + "/bad")) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    EXPECT_TRUE(covered.count(entry.path().filename().string())) << entry.path();
  }
  EXPECT_EQ(files, covered.size());
  EXPECT_GE(files, 23u); // at least 22 single-fault decks and the malformed one
}

// ------------------------------------------------------------------------------- overrides

TEST(Particles, OverlapIsAcceptedOnlyWithTheOptInAndSurvivesTheResolvedDeck) {
  const std::string deck = bad("particles_coincident.toml");
  ASSERT_FALSE(deck_error(deck).empty());
  const Scene s = read_deck(deck, {"particle[1].allow_overlap=true"});
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_FALSE(s.particles[0].allow_overlap);
  EXPECT_TRUE(s.particles[1].allow_overlap);
  EXPECT_NE(s.resolved_toml.find("allow_overlap = true"), std::string::npos);
  const Scene again = parse_deck(s.resolved_toml, "resolved.toml");
  EXPECT_TRUE(again.particles[1].allow_overlap);
  // Touching (centre distance = sum of radii) is not an overlap.
  EXPECT_EQ(deck_error(deck, {"particle[1].position=[0.002, 0.0, 0.2]"}), "");
}

TEST(Overrides, ChangeTheValues) {
  const Scene s = read_deck(good("hopper.toml"),
                            {"contact.mu_pp=0.4", "species[0].diameter=0.003", "time.dt=1e-5",
                             "contact.rolling.model=off", "contact.wall_material=\"rigid\"",
                             "run.name=sweep 7", "feed.velocity=[0, 0, -1]"});
  EXPECT_EQ(s.contact.mu_pp, 0.4);
  EXPECT_EQ(s.species[0].diameter, 0.003);
  EXPECT_EQ(s.species[1].diameter, 0.005);
  EXPECT_FALSE(s.time.dt_auto);
  EXPECT_EQ(s.time.dt, 1e-5);
  EXPECT_EQ(s.contact.rolling, RollingModel::Off);
  EXPECT_EQ(s.contact.wall_material, WallMaterial::Rigid);
  EXPECT_EQ(s.name, "sweep 7");
  EXPECT_EQ(s.feed.velocity, Vec3(0, 0, -1));
}

// The paper's symbols are not keys; the error names the keys they are (a closest-spelling guess
// would send mu_r to mu_pp).
TEST(Overrides, ThePapersFrictionSymbolsNameTheirKeys) {
  const std::string r = deck_error(good("hopper.toml"), {"contact.mu_r=0.1"});
  EXPECT_NE(r.find("unknown key 'contact.mu_r' (the rolling friction mu_r is "
                   "contact.rolling.coefficient_pp and contact.rolling.coefficient_pw)"),
            std::string::npos)
      << r;
  const std::string s = deck_error(good("hopper.toml"), {"contact.mu_s=0.3"});
  EXPECT_NE(s.find("(the sliding friction mu_s is contact.mu_pp and contact.mu_pw)"),
            std::string::npos)
      << s;
  const std::string typo = deck_error(good("hopper.toml"), {"contact.mu_p=0.3"});
  EXPECT_NE(typo.find("(did you mean 'contact.mu_pp'?)"), std::string::npos) << typo;
}

// contact.restitution sets cn through the deck's own law: the closed form without the clamp,
// the integrated scale-free equation with it; the resolved deck keeps the restitution.
TEST(Overrides, RestitutionSetsCnForTheDecksLaw) {
  const Scene clamped = read_deck(good("hopper.toml"), {"contact.restitution=0.5"});
  EXPECT_NEAR(restitution_clamped(clamped.contact.cn, 8), 0.5, 1e-9);
  EXPECT_EQ(clamped.contact.restitution, 0.5);
  const Scene free =
      read_deck(good("hopper.toml"), {"contact.restitution=0.5", "contact.clamp_normal=false"});
  EXPECT_NEAR(free.contact.cn, cn_for_restitution_unclamped(0.5, 8), 1e-15);
  const Scene root6 =
      read_deck(good("hopper.toml"), {"contact.restitution=0.5", "contact.damping_root=6"});
  EXPECT_NEAR(restitution_clamped(root6.contact.cn, 6), 0.5, 1e-9);
  EXPECT_NE(clamped.resolved_toml.find("restitution = 0.5 # cn = "), std::string::npos);
  EXPECT_EQ(clamped.resolved_toml.find("\ncn = "), std::string::npos);
  EXPECT_EQ(parse_deck(clamped.resolved_toml, "resolved.toml").contact.cn, clamped.contact.cn);
}

TEST(Overrides, LaterOverridesWin) {
  const Scene s = read_deck(good("hopper.toml"), {"contact.mu_pp=0.4", "contact.mu_pp=0.7"});
  EXPECT_EQ(s.contact.mu_pp, 0.7);
}

TEST(Overrides, CanAddAnOptionalKeyOrSection) {
  const Scene s = read_deck(good("hopper.toml"),
                            {"neighbor.skin=0.001", "time.dt=auto", "time.rayleigh_fraction=0.1"});
  EXPECT_EQ(s.neighbor.skin, 0.001);
  EXPECT_TRUE(s.time.dt_auto);
  EXPECT_EQ(s.time.dt, 0.1 * rayleigh_time(s.species[0]));
}

TEST(Overrides, AreValidatedAcrossSections) {
  // The cone's top radius below the feed's distance from the axis: caught by the enclosure check.
  const std::string m =
      deck_error(good("hopper.toml"), {"feed.center=[0.09, 0, 0.3]", "wall[0].top_radius=0.05"});
  EXPECT_NE(m.find("--set feed.center=[0.09, 0, 0.3]: feed.center = [0.09, 0, 0.3]"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("cone wall 'hopper'"), std::string::npos) << m;
}

TEST(Overrides, AreRecordedInTheResolvedDeck) {
  const Scene s = read_deck(good("hopper.toml"), {"contact.mu_pp=0.4"});
  EXPECT_NE(s.resolved_toml.find("# override: --set contact.mu_pp=0.4\n"), std::string::npos);
  EXPECT_NE(s.resolved_toml.find("mu_pp = 0.4\n"), std::string::npos);
}

// ------------------------------------------------------------------------------- warnings

// (At these steps the contacts also get few steps: that is the second warning, tested below.)
// A warning whose text holds every fragment, among the scene's warnings.
bool warns(const Scene& s, const std::vector<std::string>& fragments) {
  for (const std::string& w : s.warnings) {
    bool all = true;
    for (const std::string& f : fragments) all = all && w.find(f) != std::string::npos;
    if (all) return true;
  }
  return false;
}

// What check accepts but says (issue 9, item 10): each is a warning, the run goes on.
TEST(Warnings, QuestionableButRunnableScenesWarn) {
  // Fewer than one step per contact (stiff spheres, a long step), opted in with allow_large_dt.
  EXPECT_TRUE(warns(read_deck(good("hopper.toml"),
                              {"species[0].youngs_modulus=1e10", "species[1].youngs_modulus=1e10",
                               "time.dt=1e-5", "time.allow_large_dt=true"}),
                    {"not even one step per contact", "time.allow_large_dt = true"}));
  // A feed that starts after the end, with a bed to simulate.
  EXPECT_TRUE(warns(read_deck(good("bed.toml"), {"feed.start_time=10"}),
                    {"feed.start_time = 10", "the feed starts after the run ends"}));
  // Many snapshots.
  EXPECT_TRUE(warns(read_deck(good("hopper.toml"), {"output.snapshot_interval=1e-4"}),
                    {"output.snapshot_interval = 1e-4", "1.2e+05 snapshots"}));
  // A pack beyond what random placement reaches (but below random close packing).
  EXPECT_TRUE(warns(read_deck(good("bed.toml"), {"pack.count=8000"}),
                    {"pack.count = 8000", "the pack will likely place fewer"}));
  EXPECT_FALSE(warns(read_deck(good("bed.toml")), {"pack.count"}));
}

// The impact speed of explicit particles is each one's own speed and fall height: the fastest
// is what check sizes the contacts by, not the highest one's.
TEST(Warnings, ExplicitParticlesImpactAtTheirOwnSpeed) {
  const std::string deck = R"(
[domain]
lo = [-0.05, -0.05, 0.0]
hi = [0.05, 0.05, 0.4]
[[species]]
name = "a"
diameter = 0.003
density = 2500.0
youngs_modulus = 5e7
poisson_ratio = 0.25
feed_fraction = 1.0
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[particle]]
species = "a"
position = [0.0, 0.0, 0.2]
[[particle]]
species = "a"
position = [0.01, 0.0, 0.05]
velocity = [0.0, 0.0, -3.0]
[time]
duration = 0.1
)";
  const double g = 9.81;
  const double v_low = std::sqrt(9.0 + 2 * g * 0.05), v_high = std::sqrt(2 * g * 0.2);
  EXPECT_NEAR(expected_impact_speed(parse_deck(deck, "two.toml")), std::max(v_low, v_high), 1e-12);
}

TEST(Warnings, DtAboveAFifthOfTheRayleighTimeWarns) {
  const Scene s = read_deck(good("hopper.toml"), {"time.dt=1.5e-5"});
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("--set time.dt=1.5e-5: time.dt = 1.5e-5"), std::string::npos);
  EXPECT_NE(s.warnings[0].find("above the usual 0.2 t_R(min)"), std::string::npos);
}

TEST(Warnings, DtAboveTheStabilityLimitNeedsTheOptIn) {
  EXPECT_NE(deck_error(good("hopper.toml"), {"time.dt=3e-5"}).find("expected dt <= 0.5 t_R"),
            std::string::npos);
  const Scene s = read_deck(good("hopper.toml"), {"time.dt=3e-5", "time.allow_large_dt=true"});
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("above the stability limit"), std::string::npos);
}

// Steps per contact at the estimated impact speed (hopper.toml: feed at 0.3 m above the plug,
// 2.43 m/s): the auto dt (0.2 t_R) gives 10.9 steps for small-small, so no warning; 1.5e-5 s
// gives 7.6 and warns, naming every short contact type with its steps.
TEST(Warnings, FewStepsPerContactAtTheImpactSpeedWarns) {
  const auto steps_warning = [](const std::vector<std::string>& overrides) {
    for (const std::string& w : read_deck(good("hopper.toml"), overrides).warnings)
      if (w.find("steps per contact") != std::string::npos) return w;
    return std::string();
  };
  EXPECT_EQ(steps_warning({}), "");
  const std::string w = steps_warning({"time.dt=1.5e-5"});
  EXPECT_NE(w.find("--set time.dt=1.5e-5: time.dt = 1.5e-5: fewer than 10 steps per contact at "
                   "the estimated impact speed 2.426 m/s"),
            std::string::npos)
      << w;
  EXPECT_NE(w.find("small-small 7.567, small-large 9.069, small-wall 8.692"), std::string::npos)
      << w;
  EXPECT_EQ(w.find("large-large"), std::string::npos) << "L-L still gets 17 steps: " << w;
  // A rigid wall (twice the E*) shortens the wall contact by 2^(-2/5) = 0.76: at 1.1e-5 s every
  // contact gets >= 10 steps with walls of the particles' material (small-wall 11.9), but
  // small-wall gets 9.0 against a rigid wall.
  EXPECT_EQ(steps_warning({"time.dt=1.1e-5"}), "");
  const std::string r = steps_warning({"time.dt=1.1e-5", "contact.wall_material=rigid"});
  EXPECT_NE(r.find("(undamped Hertz t_c / dt: small-wall 8.9"), std::string::npos) << r;
}

// The shipped decks at their own dt: the demo (1e-5 s, 1.25 m/s) resolves every contact with
// at least 10 steps and gets no warning at all; the paper-dt decks (2.25e-5 s, allow_large_dt)
// do get the warning, because at that dt contacts with a small sphere get 5-8 steps
// (physics.md 2).
TEST(Warnings, ShippedDecksAtTheirOwnDt) {
  const std::string decks = std::string(SEGDEM_SOURCE_DIR) + "/decks/";
  EXPECT_TRUE(read_deck(decks + "hopper-demo.toml").warnings.empty());
  for (const char* name : {"hopper-paper-cone.toml", "hopper-paper-slot.toml"}) {
    const Scene s = read_deck(decks + name);
    bool few = false;
    for (const std::string& w : s.warnings) few |= w.find("steps per contact") != std::string::npos;
    EXPECT_TRUE(few) << name;
  }
}

// ------------------------------------------------------------------------------ round trip

void expect_same(const PlaneWall& a, const PlaneWall& b) {
  EXPECT_EQ(a.point, b.point);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.inner_radius, b.inner_radius);
  EXPECT_EQ(a.outer_radius, b.outer_radius);
}

void expect_same(const ConeWall& a, const ConeWall& b) {
  EXPECT_EQ(a.bottom_center, b.bottom_center);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.bottom_radius, b.bottom_radius);
  EXPECT_EQ(a.top_radius, b.top_radius);
  EXPECT_EQ(a.height, b.height);
}

void expect_same(const CylinderWall& a, const CylinderWall& b) {
  EXPECT_EQ(a.bottom_center, b.bottom_center);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.height, b.height);
}

void expect_same_contact(const ContactSpec& a, const ContactSpec& b) {
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.cn, b.cn);
  EXPECT_EQ(a.restitution, b.restitution);
  EXPECT_EQ(a.damping_root, b.damping_root);
  EXPECT_EQ(a.clamp_normal, b.clamp_normal);
  EXPECT_EQ(a.tangential, b.tangential);
  EXPECT_EQ(a.ct, b.ct);
  EXPECT_EQ(a.mu_pp, b.mu_pp);
  EXPECT_EQ(a.mu_pw, b.mu_pw);
  EXPECT_EQ(a.rescale_history, b.rescale_history);
  EXPECT_EQ(a.friction_normal, b.friction_normal);
  EXPECT_EQ(a.rolling, b.rolling);
  EXPECT_EQ(a.rolling_coefficient_pp, b.rolling_coefficient_pp);
  EXPECT_EQ(a.rolling_coefficient_pw, b.rolling_coefficient_pw);
  EXPECT_EQ(a.rolling_pair_rule, b.rolling_pair_rule);
  EXPECT_EQ(a.wall_material, b.wall_material);
  EXPECT_EQ(a.wall_arm, b.wall_arm);
  EXPECT_EQ(a.rolling_normal, b.rolling_normal);
  EXPECT_EQ(a.rolling_remove_twist, b.rolling_remove_twist);
}

void expect_same_feed(const FeedSpec& a, const FeedSpec& b) {
  EXPECT_EQ(a.enabled, b.enabled);
  EXPECT_EQ(a.shape, b.shape);
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.diameter, b.diameter);
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.region_height, b.region_height);
  EXPECT_EQ(a.mass_rate, b.mass_rate);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.start_time, b.start_time);
  EXPECT_EQ(a.interval, b.interval);
  EXPECT_EQ(a.target_count, b.target_count);
  EXPECT_EQ(a.target_mass, b.target_mass);
  EXPECT_EQ(a.max_attempts, b.max_attempts);
}

void expect_same_placement(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.pack.enabled, b.pack.enabled);
  EXPECT_EQ(a.pack.count, b.pack.count);
  EXPECT_EQ(a.pack.lo, b.pack.lo);
  EXPECT_EQ(a.pack.hi, b.pack.hi);
  EXPECT_EQ(a.pack.max_attempts, b.pack.max_attempts);
  EXPECT_EQ(a.pack.velocity, b.pack.velocity);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(a.particles[i].species, b.particles[i].species);
    EXPECT_EQ(a.particles[i].position, b.particles[i].position);
    EXPECT_EQ(a.particles[i].velocity, b.particles[i].velocity);
    EXPECT_EQ(a.particles[i].omega, b.particles[i].omega);
  }
}

// Every field but source_path and resolved_toml (whose header names the source).
void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.domain_lo, b.domain_lo);
  EXPECT_EQ(a.domain_hi, b.domain_hi);
  EXPECT_EQ(a.gravity, b.gravity);
  ASSERT_EQ(a.species.size(), b.species.size());
  for (std::size_t i = 0; i < a.species.size(); ++i) {
    EXPECT_EQ(a.species[i].name, b.species[i].name);
    EXPECT_EQ(a.species[i].diameter, b.species[i].diameter);
    EXPECT_EQ(a.species[i].density, b.species[i].density);
    EXPECT_EQ(a.species[i].youngs_modulus, b.species[i].youngs_modulus);
    EXPECT_EQ(a.species[i].poisson_ratio, b.species[i].poisson_ratio);
    EXPECT_EQ(a.species[i].feed_fraction, b.species[i].feed_fraction);
  }
  expect_same_contact(a.contact, b.contact);
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    EXPECT_EQ(a.walls[i].name, b.walls[i].name);
    ASSERT_EQ(a.walls[i].shape.index(), b.walls[i].shape.index());
    std::visit(
        [&](const auto& wa) {
          expect_same(wa, std::get<std::decay_t<decltype(wa)>>(b.walls[i].shape));
        },
        a.walls[i].shape);
  }
  expect_same_feed(a.feed, b.feed);
  expect_same_placement(a, b);
  EXPECT_EQ(a.time.dt, b.time.dt);
  EXPECT_EQ(a.time.dt_auto, b.time.dt_auto);
  EXPECT_EQ(a.time.rayleigh_fraction, b.time.rayleigh_fraction);
  EXPECT_EQ(a.time.duration, b.time.duration);
  EXPECT_EQ(a.time.allow_large_dt, b.time.allow_large_dt);
  EXPECT_EQ(a.neighbor.skin, b.neighbor.skin);
  EXPECT_EQ(a.neighbor.cell_size, b.neighbor.cell_size);
  EXPECT_EQ(a.output.progress_interval, b.output.progress_interval);
  EXPECT_EQ(a.output.final_state, b.output.final_state);
  EXPECT_EQ(a.output.snapshot_interval, b.output.snapshot_interval);
  EXPECT_EQ(a.output.snapshot_forces, b.output.snapshot_forces);
  EXPECT_EQ(a.checkpoint.interval, b.checkpoint.interval);
  EXPECT_EQ(a.checkpoint.wall_interval, b.checkpoint.wall_interval);
  EXPECT_EQ(a.warnings.size(), b.warnings.size());
}

// The resolved deck without its header comments.
std::string body(const std::string& resolved) {
  return resolved.substr(resolved.find("\n[run]") + 1);
}

class RoundTrip : public testing::TestWithParam<std::vector<std::string>> {};

TEST_P(RoundTrip, ResolvedDeckReadsBackToTheSameScene) {
  const std::vector<std::string>& args = GetParam();
  const Scene first = read_deck(good(args[0]), {args.begin() + 1, args.end()});
  const Scene again = parse_deck(first.resolved_toml, "resolved.toml");
  expect_same_scene(first, again);
  EXPECT_EQ(body(first.resolved_toml), body(again.resolved_toml));
}

INSTANTIATE_TEST_SUITE_P(
    Deck, RoundTrip,
    testing::Values(std::vector<std::string>{"hopper.toml"}, std::vector<std::string>{"bed.toml"},
                    std::vector<std::string>{"hopper.toml", "contact.mu_pp=0.4",
                                             "time.rayleigh_fraction=0.15",
                                             "wall[1].normal=[1e-3, 2e-3, 0.7]"},
                    std::vector<std::string>{"hopper.toml", "contact.tangential=linear",
                                             "contact.wall_arm=r_minus_delta",
                                             "contact.rolling.normal_force=clamped",
                                             "contact.rolling.remove_twist=false"},
                    std::vector<std::string>{"hopper.toml", "contact.restitution=0.6"}));

// ------------------------------------------------------------------------- derived report

TEST(DerivedReport, GivesTheNumbersOfTheBaseCase) {
  const std::string r = derived_report(read_deck(good("hopper.toml")));
  // physics.md 5: 0.576 kg of a 50/50 mixture of 2 mm and 5 mm spheres.
  EXPECT_NE(r.find("76394"), std::string::npos) << r;
  EXPECT_NE(r.find("4889"), std::string::npos) << r;
  EXPECT_NE(r.find("5.192e-05"), std::string::npos) << r; // t_R of the 2 mm spheres
  EXPECT_NE(r.find("dt / t_R(min)  0.2"), std::string::npos) << r;
  EXPECT_NE(r.find("small-large"), std::string::npos) << r;
  EXPECT_NE(r.find("large-wall"), std::string::npos) << r;
  EXPECT_NE(r.find("0.0007143"), std::string::npos) << r;               // R* of small-large, m
  EXPECT_NE(r.find("impact speed  2.426 m/s"), std::string::npos) << r; // sqrt(2 g 0.3 m)
  EXPECT_NE(r.find("particle-steps"), std::string::npos) << r;
}

TEST(DerivedReport, CountsPackAndExplicitParticles) {
  const std::string r = derived_report(read_deck(good("bed.toml")));
  EXPECT_NE(r.find("pack"), std::string::npos) << r;
  EXPECT_NE(r.find("[[particle]]"), std::string::npos) << r;
  EXPECT_NE(r.find("rigid walls"), std::string::npos) << r;
  EXPECT_NE(r.find("rolling friction off"), std::string::npos) << r;
}

} // namespace
} // namespace segdem
