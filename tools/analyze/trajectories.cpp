#include "trajectories.hpp"

#include "csv.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace segdem::analyze {

std::vector<ParticleId> select_tracked(const Frame& final_frame, const std::vector<ParticleId>& ids,
                                       int per_species, std::uint64_t seed) {
  std::vector<ParticleId> out;
  for (ParticleId id : ids) {
    if (!std::binary_search(final_frame.id.begin(), final_frame.id.end(), id))
      throw InputError("--track: particle id " + std::to_string(id) + " is not in the final " +
                       "state '" + final_frame.source + "'");
    out.push_back(id);
  }
  // Partial Fisher-Yates with the raw 64-bit engine (std:: distributions differ between
  // standard libraries; the engine's sequence does not).
  std::mt19937_64 rng(seed);
  for (std::size_t s = 0; s < final_frame.species_names.size(); ++s) {
    std::vector<ParticleId> pool;
    for (std::size_t i = 0; i < final_frame.size(); ++i)
      if (final_frame.species[i] == static_cast<SpeciesIndex>(s)) pool.push_back(final_frame.id[i]);
    const std::size_t k = std::min(pool.size(), static_cast<std::size_t>(std::max(per_species, 0)));
    for (std::size_t j = 0; j < k; ++j) {
      const std::size_t pick = j + static_cast<std::size_t>(rng() % (pool.size() - j));
      std::swap(pool[j], pool[pick]);
      out.push_back(pool[j]);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<TrackPoint> track_points(const Frame& f, int frame_index,
                                     const std::vector<ParticleId>& tracked,
                                     const AnalysisContext& ctx) {
  std::vector<TrackPoint> out;
  for (ParticleId id : tracked) {
    const auto it = std::lower_bound(f.id.begin(), f.id.end(), id);
    if (it == f.id.end() || *it != id) continue; // not inserted yet, or gone
    const std::size_t i = static_cast<std::size_t>(it - f.id.begin());
    const double h = ctx.geometry.height(f.x[i]), r = ctx.geometry.radial(f.x[i]);
    out.push_back({id, f.species[i], frame_index, f.step, f.time, f.x[i].x(), f.x[i].y(),
                   f.x[i].z(), h, r, std::min(ctx.geometry.xi(f.x[i]), 1.0), f.v[i].norm()});
  }
  return out;
}

namespace {

void sort_points(std::vector<TrackPoint>& p) {
  std::sort(p.begin(), p.end(), [](const TrackPoint& a, const TrackPoint& b) {
    return a.id != b.id ? a.id < b.id : a.frame < b.frame;
  });
}

const std::string& species_name(const std::vector<std::string>& names, std::int32_t s) {
  return names.at(static_cast<std::size_t>(s));
}

} // namespace

std::string trajectory_rows(std::vector<TrackPoint> points, const std::vector<std::string>& labels,
                            const std::vector<std::string>& species_names) {
  sort_points(points);
  std::string rows;
  for (const TrackPoint& p : points) {
    CsvRow r;
    r << p.id << species_name(species_names, p.species)
      << labels.at(static_cast<std::size_t>(p.frame)) << p.step << p.time << p.x << p.y << p.z
      << p.h << p.r << p.xi << p.speed;
    rows += r.line();
  }
  return rows;
}

std::string trajectory_summary_rows(std::vector<TrackPoint> points,
                                    const std::vector<std::string>& species_names, double v_still) {
  sort_points(points);
  std::string rows;
  for (std::size_t a = 0; a < points.size();) {
    std::size_t b = a;
    while (b < points.size() && points[b].id == points[a].id) ++b;
    // Stopped from the first frame after which every frame is at rest.
    std::size_t stop = b;
    while (stop > a && points[stop - 1].speed <= v_still) --stop;
    double path = 0;
    for (std::size_t k = a + 1; k < b; ++k)
      path += std::hypot(points[k].x - points[k - 1].x, points[k].y - points[k - 1].y,
                         points[k].z - points[k - 1].z);
    const TrackPoint& first = points[a];
    const TrackPoint& last = points[b - 1];
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // At rest from its first frame on: it stopped before it was first seen (between two
    // frames), so the stop time is unknown, not the first time.
    const double stop_time = stop < b && stop > a ? points[stop].time : nan;
    CsvRow r;
    r << first.id << species_name(species_names, first.species) << first.time << stop_time
      << stop_time - first.time << path << last.h << last.r << last.xi;
    rows += r.line();
    a = b;
  }
  return rows;
}

} // namespace segdem::analyze
