// The feed on its own (insertion.hpp), against what the deck reference promises: the first event
// at start_time inserts the mass of its interval, "whole_sphere" keeps every sphere inside the
// inlet while "center" only keeps the centres inside it, and an event that finds no place names
// the species that blocked it.
#include "segdem/insertion.hpp"
#include "segdem/materials.hpp"
#include "test_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace segdem {
namespace {

Scene feed_scene(FeedPlacement placement) {
  Scene s = scenes::paper_scene(1e-5, 1.0);
  FeedSpec& f = s.feed;
  f.enabled = true;
  f.shape = InletShape::Circle;
  f.center = Vec3(0, 0, 0);
  f.diameter = 0.02;
  f.region_height = 0.05;
  f.mass_rate = 0.02;
  f.start_time = 0.01;
  f.interval = 0.002;
  f.target_count = 100000;
  f.max_attempts = 200;
  f.placement = placement;
  return s;
}

double mass_of(const Scene& s, int species) {
  const SpeciesSpec& sp = s.species[static_cast<std::size_t>(species)];
  return sp.density * std::numbers::pi / 6 * std::pow(sp.diameter, 3);
}

TEST(Feed, TheFirstEventAtStartTimeInsertsTheMassOfItsInterval) {
  const Scene s = feed_scene(FeedPlacement::WholeSphere);
  const MaterialTable m(s);
  Feed feed(s, m);
  const auto step_at = [&](double t) { return static_cast<std::int64_t>(std::llround(t / 1e-5)); };
  EXPECT_FALSE(feed.event_due(step_at(0.0099)));
  ASSERT_TRUE(feed.event_due(step_at(0.01)));
  ParticleId next = 0;
  FeedEventReport report;
  const std::vector<NewParticle> placed = feed.run_event(0.01, {}, next, report);
  ASSERT_GT(placed.size(), 0u) << "particles at start_time";
  double mass = 0;
  for (const NewParticle& p : placed) mass += mass_of(s, p.species);
  const double due = s.feed.mass_rate * s.feed.interval; // the interval the event opens
  EXPECT_GE(mass, due);
  EXPECT_LT(mass, due + mass_of(s, 1)); // stops at the first particle past what is due
}

// The largest distance of a placed centre from the inlet axis, per species, over many events.
std::vector<double> reach(FeedPlacement placement) {
  const Scene s = feed_scene(placement);
  const MaterialTable m(s);
  Feed feed(s, m);
  std::vector<double> out(2, 0.0);
  ParticleId next = 0;
  for (int e = 0; e < 400; ++e) {
    FeedEventReport report;
    // No obstacles: every event places into an empty region, so reach is the rule's alone.
    for (const NewParticle& p : feed.run_event(0.01 + e * 0.002, {}, next, report))
      out[static_cast<std::size_t>(p.species)] =
          std::max(out[static_cast<std::size_t>(p.species)], std::hypot(p.x.x(), p.x.y()));
  }
  return out;
}

TEST(Feed, WholeSphereKeepsSpheresInsideTheInletCenterOnlyTheCentres) {
  const std::vector<double> whole = reach(FeedPlacement::WholeSphere);
  const std::vector<double> center = reach(FeedPlacement::Center);
  const double half = 0.01, r[2] = {0.001, 0.0025};
  for (int k = 0; k < 2; ++k) {
    EXPECT_LE(whole[k], half - r[k] + 1e-15) << "species " << k;
    EXPECT_GT(whole[k], 0.9 * (half - r[k])) << "species " << k << " should reach near its limit";
    EXPECT_LE(center[k], half + 1e-15) << "species " << k;
    EXPECT_GT(center[k], half - r[k])
        << "species " << k << ": a centre past the whole-sphere limit";
  }
}

TEST(Feed, AnEventThatFindsNoPlaceNamesTheSpeciesThatBlockedIt) {
  const Scene s = feed_scene(FeedPlacement::WholeSphere);
  const MaterialTable m(s);
  Feed feed(s, m);
  // One obstacle filling the whole insertion region.
  const std::vector<Obstacle> wall_of_grains{{Vec3(0, 0, 0.025), 0.2}};
  ParticleId next = 0;
  FeedEventReport report;
  EXPECT_TRUE(feed.run_event(0.01, wall_of_grains, next, report).empty());
  EXPECT_EQ(report.inserted, 0);
  EXPECT_EQ(report.requested, 1); // it gives up at the first particle
  const std::vector<std::int64_t>& blocked = feed.blocked_events();
  ASSERT_EQ(blocked.size(), 2u);
  EXPECT_EQ(blocked[0] + blocked[1], 1);
  feed.run_event(0.012, {}, next, report); // an empty region: nothing more is blocked
  EXPECT_EQ(feed.blocked_events()[0] + feed.blocked_events()[1], 1);
}

} // namespace
} // namespace segdem
