#include "mixing.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace segdem::analyze {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
} // namespace

double sphere_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

std::optional<BinaryMixture> binary_mixture(const Scene& scene, std::string& why) {
  if (scene.species.size() != 2) {
    why = "the deck has " + std::to_string(scene.species.size()) +
          " species; the mixing indices are defined for a binary mixture";
    return std::nullopt;
  }
  const SpeciesSpec& a = scene.species[0];
  const SpeciesSpec& b = scene.species[1];
  if (a.diameter == b.diameter) {
    why = "both species have diameter " + std::to_string(a.diameter) +
          " m: no small and large species";
    return std::nullopt;
  }
  BinaryMixture m;
  m.small = a.diameter < b.diameter ? 0 : 1;
  m.large = 1 - m.small;
  const SpeciesSpec& s = scene.species[static_cast<std::size_t>(m.small)];
  const SpeciesSpec& l = scene.species[static_cast<std::size_t>(m.large)];
  m.P = s.feed_fraction;
  m.w_small = sphere_volume(0.5 * s.diameter);
  m.w_large = sphere_volume(0.5 * l.diameter);
  m.d_large = l.diameter;
  if (!(m.P > 0 && m.P < 1)) {
    why = "the feed fraction of '" + s.name + "' is " + std::to_string(m.P) +
          ": the indices need both species in the feed";
    return std::nullopt;
  }
  return m;
}

BedSelection select_bed(const Frame& f, const ContactGraph& g, double v_still) {
  BedSelection b;
  b.resting.assign(f.size(), 0);
  b.sampled.assign(f.size(), 0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.v[i].norm() > v_still) {
      ++b.n_moving;
      continue;
    }
    b.resting[i] = 1;
    if (g.particle_cn(i) == 0) {
      ++b.n_no_contact;
      continue;
    }
    b.sampled[i] = 1;
  }
  return b;
}

ParticleSamples particle_samples(const Frame& f, const ContactGraph& g, const BinaryMixture& m) {
  const std::size_t n = f.size();
  ParticleSamples s;
  s.c.assign(n, kNaN);
  s.volume.assign(n, 0);
  s.unlike.assign(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    auto vol = [&](std::size_t k) { return sphere_volume(f.radius[k]); };
    double v_small = f.species[i] == m.small ? vol(i) : 0, v_all = vol(i);
    int unlike = 0;
    for (std::int64_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const std::size_t j = static_cast<std::size_t>(g.partner[static_cast<std::size_t>(e)]);
      v_all += vol(j);
      if (f.species[j] == m.small) v_small += vol(j);
      if (f.species[j] != f.species[i]) ++unlike;
    }
    s.c[i] = v_small / v_all;
    s.volume[i] = v_all;
    if (g.particle_cn(i) > 0) s.unlike[i] = static_cast<double>(unlike) / g.particle_cn(i);
  }
  return s;
}

void MixingSums::add(double c, double w, double sample_volume, double u, double P) {
  ++n;
  weight += w;
  sq_dev += w * (c - P) * (c - P);
  volume += w * sample_volume;
  unlike += u;
}

double poole_variance(const BinaryMixture& m, double sample_volume) {
  return m.P * (1 - m.P) * (m.P * m.w_large + (1 - m.P) * m.w_small) / sample_volume;
}

MixingValues mixing_values(const MixingSums& s, const BinaryMixture& m,
                           const MixingReference& ref) {
  MixingValues v;
  v.n = s.n;
  if (s.n == 0) {
    v.s2 = v.psmi = v.psmi_poole = v.unlike = v.unlike_ratio = kNaN;
    return v;
  }
  const double s0 = m.P * (1 - m.P);
  v.s2 = s.s2();
  // Poole's form assumes samples much larger than one large particle; for the few-particle
  // samples of contact neighbourhoods it can exceed P(1 - P) (e.g. chi = 0.75, 2 and 5 mm
  // spheres), where it means nothing: no value then.
  const double s_poole = poole_variance(m, s.volume / s.weight);
  v.psmi_poole = s_poole < s0 ? (s0 - v.s2) / (s0 - s_poole) : kNaN;
  v.psmi = ref.measured ? (s0 - v.s2) / (s0 - ref.s2) : kNaN;
  v.unlike = s.unlike / static_cast<double>(s.n);
  v.unlike_ratio = ref.measured && ref.unlike > 0 ? v.unlike / ref.unlike : kNaN;
  return v;
}

LaceyResult lacey_index(const Frame& f, const std::vector<char>& resting, const BinaryMixture& m,
                        const Vec3& domain_lo, double cell, int min_particles) {
  struct Cell {
    std::int64_t n = 0;
    double v_small = 0, v_all = 0;
  };
  std::map<std::array<std::int64_t, 3>, Cell> cells; // ordered: sums are reproducible
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!resting[i]) continue;
    const Vec3 rel = (f.x[i] - domain_lo) / cell;
    Cell& c = cells[{static_cast<std::int64_t>(std::floor(rel.x())),
                     static_cast<std::int64_t>(std::floor(rel.y())),
                     static_cast<std::int64_t>(std::floor(rel.z()))}];
    const double v = sphere_volume(f.radius[i]);
    ++c.n;
    c.v_all += v;
    if (f.species[i] == m.small) c.v_small += v;
  }
  LaceyResult r;
  r.cell = cell;
  double w_sum = 0, sq_sum = 0;
  // physics.md 4.3: cells with few particles or under 30 % solid (the free surface, cells cut
  // by a wall) are dropped.
  const double min_solid = 0.3 * cell * cell * cell;
  for (const auto& [key, c] : cells) {
    if (c.n < min_particles || c.v_all < min_solid) {
      ++r.cells_dropped;
      continue;
    }
    ++r.cells_used;
    const double ck = c.v_small / c.v_all;
    w_sum += c.v_all;
    sq_sum += c.v_all * (ck - m.P) * (ck - m.P);
  }
  if (r.cells_used == 0) {
    r.index = kNaN;
    return r;
  }
  const double s2 = sq_sum / w_sum;
  const double s0 = m.P * (1 - m.P);
  const double sr = poole_variance(m, w_sum / static_cast<double>(r.cells_used));
  r.index = sr < s0 ? (s0 - s2) / (s0 - sr) : kNaN; // cells too small for Poole's form
  return r;
}

double segregation_spread(const std::vector<double>& v_small, const std::vector<double>& v_large) {
  double vs = 0, vl = 0;
  for (std::size_t k = 0; k < v_small.size(); ++k) {
    vs += v_small[k];
    vl += v_large[k];
  }
  if (vs + vl <= 0) return kNaN;
  const double cbar = vs / (vs + vl);
  if (cbar <= 0 || cbar >= 1) return kNaN;
  double sq = 0;
  for (std::size_t k = 0; k < v_small.size(); ++k) {
    const double w = v_small[k] + v_large[k];
    if (w <= 0) continue;
    const double ck = v_small[k] / w;
    sq += w * (ck - cbar) * (ck - cbar);
  }
  return std::sqrt(sq / (vs + vl)) / std::sqrt(cbar * (1 - cbar));
}

} // namespace segdem::analyze
