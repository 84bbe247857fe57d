// What random sequential addition reaches in a still feed column, measured with the Feed itself:
// events into a column whose earlier particles stay where they were placed (the obstacles of
// every later event), until the first event that cannot place all it owes. The column fraction
// reached then is the one feed_column.hpp defines; `segdem check` warns above
// kFeedColumnLimit, which must lie below what the default rule reaches in the paper's inlets
// (else the warning comes too late) and not far below it (else it cries wolf).
#include "segdem/feed_column.hpp"
#include "segdem/insertion.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/materials.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>
#include <string>

#ifndef SEGDEM_SOURCE_DIR
#error "SEGDEM_SOURCE_DIR must name the repository (tests/unit/CMakeLists.txt)"
#endif

namespace segdem {
namespace {

// decks/paper-reduced.toml with a still feed (no gravity, no velocity: nothing leaves the
// column) through an inlet `diameter` wide, 50 mm high; the feed keys the deck leaves to their
// defaults (placement, order, max_attempts) keep them unless `extra` sets them.
Scene still_column(double diameter, std::vector<std::string> extra = {}) {
  std::vector<std::string> set{"gravity.g=[0.0, 0.0, 0.0]",
                               "feed.velocity=[0.0, 0.0, 0.0]",
                               "feed.diameter=" + std::to_string(diameter),
                               "feed.region_height=0.05",
                               "feed.mass_rate=0.002",
                               "feed.interval=0.002",
                               "feed.target_mass=1.0"};
  for (std::string& e : extra) set.push_back(std::move(e));
  Scene s = read_deck(std::string(SEGDEM_SOURCE_DIR) + "/decks/paper-reduced.toml", set);
  return s;
}

// The column fraction (solid volume per species over its centres' prism, summed) when the first
// event comes short, averaged over kSeeds seeds (one fill jams at a fraction that varies by
// several events' worth).
constexpr int kSeeds = 8;

double jamming_fraction_one(const Scene& s) {
  const MaterialTable m(s);
  Feed feed(s, m);
  std::vector<Obstacle> column;
  ParticleId next = 0;
  for (int e = 0; e < 10000; ++e) {
    FeedEventReport report;
    const std::vector<NewParticle> placed =
        feed.run_event(s.feed.start_time + e * s.feed.interval, column, next, report);
    for (const NewParticle& p : placed) column.push_back({p.x, m.species(p.species).radius});
    if (report.inserted < report.requested) break;
  }
  // The measure of feed_column_load: per event of mass_rate * interval, scaled to what was placed.
  const FeedColumnLoad unit = feed_column_load(s);
  const double event_mass = s.feed.mass_rate * s.feed.interval;
  return unit.per_event_total * feed.state().inserted_mass / event_mass;
}

double jamming_fraction(Scene s) {
  double sum = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    s.seed = static_cast<std::uint64_t>(seed);
    sum += jamming_fraction_one(s);
  }
  return sum / kSeeds;
}

TEST(FeedCapacity, TheWarningLimitLiesJustBelowWhatTheDefaultRuleReaches) {
  for (const double d : {0.010, 0.020}) {
    const Scene s = still_column(d);
    ASSERT_EQ(s.feed.placement, FeedPlacement::Center);
    ASSERT_EQ(s.feed.order, FeedOrder::LargestFirst);
    const double reached = jamming_fraction(s);
    std::printf("still column %.0f mm, centre, largest first, %d attempts: jams at %.3f\n", d * 1e3,
                s.feed.max_attempts, reached);
    EXPECT_GE(reached, kFeedColumnLimit) << "inlet " << d << " m: the warning comes too late";
    EXPECT_LE(reached, 2.0 * kFeedColumnLimit) << "inlet " << d
                                               << " m: the warning is far "
                                                  "below what the rule reaches";
  }
}

// For the record (docs/physics.md 6): every rule in the paper's 2 d_L and 4 d_L inlets, at
// several max_attempts. More attempts fill a column further.
TEST(FeedCapacity, EveryRuleAndAttemptCount) {
  for (const double d : {0.010, 0.020})
    for (const char* placement : {"center", "whole_sphere"})
      for (const char* order : {"largest_first", "interleaved"}) {
        double first = 0, reached = 0;
        for (const int attempts : {50, 200, 1000, 4000}) {
          const Scene s = still_column(d, {std::string("feed.placement=\"") + placement + "\"",
                                           std::string("feed.order=\"") + order + "\"",
                                           "feed.max_attempts=" + std::to_string(attempts)});
          reached = jamming_fraction(s);
          std::printf("still column %2.0f mm, %-12s %-13s %4d attempts: jams at %.3f\n", d * 1e3,
                      placement, order, attempts, reached);
          if (attempts == 50) first = reached;
        }
        EXPECT_GT(reached, first + 0.03) << "4000 attempts fill further than 50";
      }
}

// feed_column_load against closed forms: with no gravity a centre placed at u falls out after
// u / v0, a mean of h / (2 v0); from rest under g after sqrt(2u/g), a mean of (2/3) sqrt(2h/g).
TEST(FeedCapacity, ColumnLoadMatchesClosedForms) {
  Scene s = still_column(0.010, {"feed.velocity=[0.0, 0.0, -2.0]"});
  const double h_small = 0.05 - 0.002, h_large = 0.05 - 0.005;
  FeedColumnLoad load = feed_column_load(s);
  EXPECT_NEAR(load.residence_s[0], h_small / 4.0, 1e-12);
  EXPECT_NEAR(load.residence_s[1], h_large / 4.0, 1e-12);
  // Per event: the species' solid volume over its prism (centre placement: the whole inlet).
  const double solid = 0.002 * 0.002 / 900.0 * 0.5; // mass rate * interval / rho * fraction
  EXPECT_NEAR(load.per_event[0], solid / (std::numbers::pi * 0.005 * 0.005 * h_small), 1e-12);
  EXPECT_NEAR(load.in_column[1], load.per_event[1] * (h_large / 4.0 + 0.002) / 0.002,
              1e-12 * load.in_column[1]);
  s = still_column(0.010, {"gravity.g=[0.0, 0.0, -9.81]"});
  load = feed_column_load(s);
  EXPECT_NEAR(load.residence_s[0], 2.0 / 3.0 * std::sqrt(2 * h_small / 9.81), 1e-4);
  // Nothing leaves a still column: infinite, never NaN, and a species not fed fills nothing.
  s = still_column(0.010, {"species[0].feed_fraction=0.0", "species[1].feed_fraction=1.0"});
  load = feed_column_load(s);
  EXPECT_TRUE(std::isinf(load.residence_s[0]) && std::isinf(load.in_column_total));
  EXPECT_EQ(load.in_column[0], 0.0);
  EXPECT_FALSE(std::isnan(load.in_column_total));
  // Whole spheres wider than the inlet: no room, flagged.
  s = still_column(0.004, {"feed.placement=\"whole_sphere\"", "feed.velocity=[0.0, 0.0, -1.0]"});
  EXPECT_TRUE(feed_column_load(s).no_room);
  EXPECT_FALSE(feed_column_load(still_column(0.004)).no_room);
}

// In a crowded stream the events keep coming short, and what they place must still keep the mix:
// largest first, an event that stopped at its first failure fed only large spheres into a
// crowded column (5 % small by volume on the paper's slot deck). The stream here: the column's
// particles move down 1 mm per event and leave at the bottom, fed faster than the column
// takes.
TEST(FeedCapacity, ACrowdedStreamKeepsTheMix) {
  for (const double d : {0.010, 0.020}) {
    const Scene s = still_column(d, {"feed.mass_rate=0.1"});
    const MaterialTable m(s);
    Feed feed(s, m);
    std::vector<Obstacle> column;
    ParticleId next = 0;
    const double v_large = std::pow(m.species(1).radius, 3) * 4.0 / 3.0 * std::numbers::pi;
    double worst = 0;
    for (int e = 0; e < 1000; ++e) {
      for (Obstacle& o : column) o.x.z() -= 0.001;
      std::erase_if(column, [&](const Obstacle& o) { return o.x.z() < s.feed.center.z() - o.r; });
      FeedEventReport report;
      for (const NewParticle& p :
           feed.run_event(s.feed.start_time + e * s.feed.interval, column, next, report))
        column.push_back({p.x, m.species(p.species).radius});
      const std::vector<double>& v = feed.state().fed_volume;
      worst = std::max(worst, std::abs(v[0] - 0.5 * (v[0] + v[1])) / v_large);
    }
    std::printf("crowded stream, %.0f mm: %lld of 1000 events short, the mix at most %.2f large "
                "spheres off\n",
                d * 1e3, static_cast<long long>(feed.state().shortfall_events), worst);
    EXPECT_LE(worst, 4.0) << "inlet " << d << " m";
    EXPECT_GE(feed.state().shortfall_events, 500) << "the stream should be crowded";
  }
}

} // namespace
} // namespace segdem
