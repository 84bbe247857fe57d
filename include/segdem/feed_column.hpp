// How full the feed's insertion region is, from the deck alone: what one event must fit, and
// what the region holds once the stream is steady (the particles of earlier events that have
// not yet fallen out of it). `segdem check` prints both and warns when the steady column is
// fuller than random sequential addition reaches. No MPI here.
#pragma once

#include "segdem/scene.hpp"

#include <vector>

namespace segdem {

// Random sequential addition of the feed rule (centre placement, largest first, the default
// max_attempts) into a still column of the paper's inlets (10 and 20 mm across, 50 mm high, the
// 2 and 5 mm mixture at chi = 50 %) jams at a column fraction of about this value or more
// (test_feed_capacity measures it): a steady column fuller than this falls behind.
inline constexpr double kFeedColumnLimit = 0.2;

struct FeedColumnLoad {
  // Per species: solid volume over the volume of the prism its centres may occupy (the inlet,
  // less the radius at the edge for "whole_sphere", times region_height - diameter).
  std::vector<double> per_event; // of one event's mass
  std::vector<double> in_column; // of the mass the region holds in a steady stream
  double per_event_total = 0;    // the sums over the species
  double in_column_total = 0;
  // Per species: the mean time a centre placed in the region takes to fall out of its bottom
  // (gravity and feed.velocity along z); infinite when it never does (the column fractions are
  // then infinite too).
  std::vector<double> residence_s;
  // A fed species has no room for its centres (whole-sphere placement in an inlet narrower than
  // its diameter): its fractions are infinite.
  bool no_room = false;
};

FeedColumnLoad feed_column_load(const Scene& s);

} // namespace segdem
