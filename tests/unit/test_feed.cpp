// The feed on its own (insertion.hpp), against what the deck reference promises: the first event
// at start_time inserts the mass of its interval, "whole_sphere" keeps every sphere inside the
// inlet while "center" only keeps the centres inside it, and an event that finds no place names
// the species that blocked it. feed.order: "largest_first" places every large sphere of an event
// before any small one, "interleaved" in the order the volume tracking draws them; both place the
// same species counts per event and keep the long-run mix within one particle of feed_fraction.
#include "segdem/insertion.hpp"
#include "segdem/materials.hpp"
#include "test_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace segdem {
namespace {

Scene feed_scene(FeedPlacement placement, FeedOrder order = FeedOrder::LargestFirst) {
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
  f.order = order;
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

// region_box is where the caller gathers obstacles (widened by the largest radius): every placed
// sphere, not only its centre, must lie in it, or an obstacle near the edge goes unseen.
TEST(Feed, RegionBoxHoldsEveryPlacedSphere) {
  for (const FeedPlacement placement : {FeedPlacement::WholeSphere, FeedPlacement::Center}) {
    const Scene s = feed_scene(placement);
    Feed feed(s, MaterialTable(s));
    Vec3 lo, hi;
    feed.region_box(lo, hi);
    ParticleId next = 0;
    double widest = 0;
    for (int e = 0; e < 400; ++e) {
      FeedEventReport report;
      for (const NewParticle& p : feed.run_event(0.01 + e * 0.002, {}, next, report)) {
        const double r = 0.5 * s.species[static_cast<std::size_t>(p.species)].diameter;
        EXPECT_TRUE(((p.x.array() - r) >= lo.array()).all() &&
                    ((p.x.array() + r) <= hi.array()).all())
            << "id " << p.id << " at " << p.x.transpose() << ", r " << r;
        widest = std::max(widest, std::hypot(p.x.x(), p.x.y()) + r);
      }
    }
    EXPECT_GT(widest, 0.9 * (hi.x() - lo.x()) / 2) << "the box is not far too wide";
  }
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

// One event at t = 0.01 s into an insertion region that one huge obstacle fills.
FeedEventReport event_into_full_region(Feed& feed, ParticleId& next) {
  const std::vector<Obstacle> wall_of_grains{{Vec3(0, 0, 0.025), 0.2}};
  FeedEventReport report;
  EXPECT_TRUE(feed.run_event(0.01, wall_of_grains, next, report).empty());
  EXPECT_EQ(report.inserted, 0);
  return report;
}

TEST(Feed, AnEventThatFindsNoPlaceNamesTheSpeciesThatBlockedIt) {
  const Scene s = feed_scene(FeedPlacement::WholeSphere, FeedOrder::Interleaved);
  Feed feed(s, MaterialTable(s));
  ParticleId next = 0;
  FeedEventReport report = event_into_full_region(feed, next);
  EXPECT_EQ(report.requested, 1); // interleaved, it gives up at the first particle
  const std::vector<std::int64_t>& blocked = feed.blocked_events();
  ASSERT_EQ(blocked.size(), 2u);
  EXPECT_EQ(blocked[0] + blocked[1], 1);
  feed.run_event(0.012, {}, next, report); // an empty region: nothing more is blocked
  EXPECT_EQ(feed.blocked_events()[0] + feed.blocked_events()[1], 1);
}

// Largest first in a full region: the first drawn particle is small (equal deficits, the first
// species wins), the large one drawn after it is tried first and fails, which ends the event for
// everything drawn after the large one; the small one drawn before it is still tried.
TEST(Feed, LargestFirstAFailureEndsTheEventForWhatWasDrawnAfterIt) {
  const Scene s = feed_scene(FeedPlacement::Center, FeedOrder::LargestFirst);
  Feed feed(s, MaterialTable(s));
  ParticleId next = 0;
  EXPECT_EQ(event_into_full_region(feed, next).requested, 2);
  EXPECT_EQ(feed.blocked_events()[0], 1);
  EXPECT_EQ(feed.blocked_events()[1], 1);
}

// Runs `events` events; every third one meets an obstacle that leaves room for only part of
// what is owed, so shortfalls and their carry-over are exercised too. `complete` (if given)
// says which events placed all they owed.
std::vector<std::vector<NewParticle>> run_events(Feed& feed, int events,
                                                 std::vector<bool>* complete = nullptr) {
  std::vector<std::vector<NewParticle>> out;
  ParticleId next = 0;
  for (int e = 0; e < events; ++e) {
    FeedEventReport report;
    std::vector<Obstacle> obstacles;
    // Leaves only a layer at the bottom edge of the column, room for small spheres only.
    if (e % 3 == 2) obstacles.push_back(Obstacle{Vec3(0, 0, 0.028), 0.0265});
    out.push_back(feed.run_event(0.01 + e * 0.002, obstacles, next, report));
    if (complete) complete->push_back(report.inserted == report.requested);
  }
  return out;
}

TEST(Feed, LargestFirstPlacesEveryLargeSphereOfAnEventBeforeAnySmallOne) {
  const Scene s = feed_scene(FeedPlacement::Center, FeedOrder::LargestFirst);
  const MaterialTable m(s);
  Feed feed(s, m);
  int mixed_events = 0;
  for (const std::vector<NewParticle>& event : run_events(feed, 300)) {
    bool seen_small = false, seen_large = false;
    for (const NewParticle& p : event) {
      if (p.species == 0) seen_small = true;
      if (p.species == 1) {
        EXPECT_FALSE(seen_small) << "a large sphere placed after a small one, id " << p.id;
        seen_large = true;
      }
    }
    mixed_events += seen_small && seen_large;
  }
  EXPECT_GT(mixed_events, 50) << "the test needs events that place both species";
}

// Interleaved: each particle is the species next_species names for the volume fed so far (a
// replay from the placed particles alone).
TEST(Feed, InterleavedPlacesTheSpeciesInTheOrderTheTrackingDrawsThem) {
  const Scene s = feed_scene(FeedPlacement::Center, FeedOrder::Interleaved);
  const MaterialTable m(s);
  Feed feed(s, m);
  const std::vector<double> fractions{0.5, 0.5};
  const std::vector<double> volume{std::pow(0.002, 3) * std::numbers::pi / 6,
                                   std::pow(0.005, 3) * std::numbers::pi / 6};
  std::vector<double> fed(2, 0.0);
  int switches = 0, previous = -1;
  for (const std::vector<NewParticle>& event : run_events(feed, 300))
    for (const NewParticle& p : event) {
      ASSERT_EQ(p.species, next_species(fed, fractions, volume)) << "id " << p.id;
      fed[static_cast<std::size_t>(p.species)] += volume[static_cast<std::size_t>(p.species)];
      switches += previous >= 0 && p.species != previous;
      previous = p.species;
    }
  EXPECT_GT(switches, 150) << "interleaved: the species alternate within events";
}

// The fed volume of each species, counted from the placed particles.
std::vector<double> fed_volume(const Scene& s, const std::vector<std::vector<NewParticle>>& events,
                               std::size_t upto) {
  std::vector<double> v(2, 0.0);
  for (std::size_t e = 0; e < upto; ++e)
    for (const NewParticle& p : events[e])
      v[static_cast<std::size_t>(p.species)] += mass_of(s, p.species) / 900.0;
  return v;
}

// A short event may leave a deficit (largest first: the small spheres it could not place); the
// next complete event makes it up, so the check is after every event that placed all it owed.
// "One particle" is one of the largest: an event that owes half a large sphere places a whole.
TEST(Feed, EitherOrderKeepsTheLongRunMixWithinOneParticleOfTheFeedFraction) {
  for (const FeedOrder order : {FeedOrder::LargestFirst, FeedOrder::Interleaved}) {
    const Scene s = feed_scene(FeedPlacement::Center, order);
    const MaterialTable m(s);
    Feed feed(s, m);
    std::vector<bool> complete;
    const auto events = run_events(feed, 300, &complete);
    EXPECT_GT(feed.state().shortfall_events, 50) << "the obstacles should leave events short";
    int checked = 0;
    for (std::size_t upto = 1; upto <= events.size(); ++upto) {
      if (!complete[upto - 1]) continue;
      ++checked;
      const std::vector<double> v = fed_volume(s, events, upto);
      const double total = v[0] + v[1];
      for (int k = 0; k < 2; ++k) {
        const double one = mass_of(s, 1) / 900.0;
        EXPECT_LE(std::abs(v[k] - 0.5 * total), one)
            << "species " << k << " after " << upto << " events, order "
            << (order == FeedOrder::LargestFirst ? "largest_first" : "interleaved");
      }
    }
    EXPECT_GT(checked, 150);
  }
}

// The rule of before 2026-12-25, written out again from its description (draw the species with
// the largest deficit, place it, stop the event at the first particle that finds no place, owe
// the rest), must draw the same species and sum the same masses and volumes, bit for bit, as
// feed.order = "interleaved": decks that name the old rule keep their results. (Positions come
// from the unchanged try_place; a run against the build of fd24e45 matched in every dataset.)
TEST(Feed, InterleavedDrawsAndSumsAsTheOldRule) {
  const Scene s = feed_scene(FeedPlacement::WholeSphere, FeedOrder::Interleaved);
  const MaterialTable m(s);
  Feed feed(s, m);
  const std::vector<double> fractions{0.5, 0.5};
  std::vector<double> volume, mass;
  for (int k = 0; k < 2; ++k) {
    const double r = m.species(k).radius;
    mass.push_back(m.species(k).mass);
    volume.push_back(4.0 / 3.0 * std::numbers::pi * r * r * r);
  }
  std::vector<double> fed(2, 0.0);
  double inserted_mass = 0;
  std::int64_t compared = 0;
  const std::vector<std::vector<NewParticle>> events = run_events(feed, 300);
  for (std::size_t e = 0; e < events.size(); ++e) {
    const double t = 0.01 + static_cast<double>(e) * 0.002;
    const double due = s.feed.mass_rate * (t - s.feed.start_time + s.feed.interval);
    for (const NewParticle& p : events[e]) {
      ASSERT_LT(inserted_mass, due) << "event " << e << " placed past what was due";
      ASSERT_EQ(p.species, next_species(fed, fractions, volume)) << "event " << e;
      fed[static_cast<std::size_t>(p.species)] += volume[static_cast<std::size_t>(p.species)];
      inserted_mass += mass[static_cast<std::size_t>(p.species)];
      ++compared;
    }
  }
  // The same sums in the same order: bitwise, not within a tolerance.
  EXPECT_EQ(feed.state().inserted_mass, inserted_mass);
  EXPECT_EQ(feed.state().fed_volume, fed);
  EXPECT_GT(compared, 1000);
}

} // namespace
} // namespace segdem
