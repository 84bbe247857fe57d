#include "segdem/feed_column.hpp"

#include "segdem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segdem {

namespace {

// The time to fall a height u from downward speed v0 with downward acceleration a, in the form
// that needs no case for a = 0 (and is exact where a < 0 still reaches u); infinite if never.
double fall_time(double u, double v0, double a) {
  const double disc = v0 * v0 + 2 * a * u;
  if (u <= 0) return 0;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double denom = v0 + std::sqrt(disc);
  return denom > 0 ? 2 * u / denom : std::numeric_limits<double>::infinity();
}

// The mean of fall_time over a start height uniform in [0, h] (midpoint rule, 256 points: the
// integrand is smooth, and the figure is an estimate).
double mean_fall_time(double h, double v0, double a) {
  constexpr int kPoints = 256;
  double sum = 0;
  for (int i = 0; i < kPoints; ++i) sum += fall_time(h * (i + 0.5) / kPoints, v0, a);
  return sum / kPoints;
}

} // namespace

FeedColumnLoad feed_column_load(const Scene& s) {
  FeedColumnLoad out;
  const FeedSpec& f = s.feed;
  double mixture_density = 0; // mass per unit solid volume of the feed mixture
  for (const SpeciesSpec& sp : s.species) mixture_density += sp.feed_fraction * sp.density;
  const double v0 = -f.velocity.z(), a = -s.gravity.z();
  for (const SpeciesSpec& sp : s.species) {
    const double r = sp.diameter / 2;
    const double margin = f.placement == FeedPlacement::WholeSphere ? r : 0.0;
    const double area =
        f.shape == InletShape::Circle
            ? kPi * std::pow(std::max(0.0, f.diameter / 2 - margin), 2)
            : std::max(0.0, f.length - 2 * margin) * std::max(0.0, f.width - 2 * margin);
    const double height = std::max(0.0, f.region_height - 2 * r);
    // The centres' prism; a flat one (a sphere as tall as the region) still holds a layer.
    const double volume = area * std::max(height, 1e-3 * sp.diameter);
    const double solid_rate = mixture_density > 0 ? f.mass_rate * sp.feed_fraction / mixture_density
                                                  : 0.0; // m^3 of this species per s
    const double residence = mean_fall_time(height, v0, a);
    // A species the feed never draws fills nothing (and 0 * inf would be NaN).
    const double inf = std::numeric_limits<double>::infinity();
    const double event = solid_rate == 0 ? 0.0 : area > 0 ? solid_rate * f.interval / volume : inf;
    const double column = solid_rate == 0 ? 0.0
                          : area > 0      ? solid_rate * (residence + f.interval) / volume
                                          : inf;
    if (solid_rate > 0 && area == 0) out.no_room = true;
    out.per_event.push_back(event);
    out.in_column.push_back(column);
    out.residence_s.push_back(residence);
    out.per_event_total += event;
    out.in_column_total += column;
  }
  return out;
}

} // namespace segdem
