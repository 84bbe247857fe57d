// Mixing and segregation indices of a binary mixture (physics.md section 4): the particle-scale
// mixing index (Chandratilleke form, volume concentrations), the unlike-neighbour fraction, the
// Lacey index on a grid, and a single-number segregation measure from c(r).
#pragma once

#include "contacts.hpp"
#include "frame.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace segdem::analyze {

double sphere_volume(double r);

// The two species of the deck: the one of smaller diameter is "small". P is the small volume
// fraction of the feed (its feed_fraction).
struct BinaryMixture {
  int small = 0, large = 1;
  double P = 0;                    // volume fraction of small particles in the feed
  double w_small = 0, w_large = 0; // single-particle volumes, m^3
  double d_large = 0;
};
// nullopt with `why` filled when the scene is not a two-size mixture.
std::optional<BinaryMixture> binary_mixture(const Scene& scene, std::string& why);

// Which particles count for the bed indices: at rest (|v| <= v_still) and, for the
// neighbour-based indices, with at least one particle contact.
struct BedSelection {
  std::vector<char> resting;     // |v| <= v_still
  std::vector<char> sampled;     // resting and particle CN > 0
  std::int64_t n_moving = 0;     // excluded: |v| > v_still
  std::int64_t n_no_contact = 0; // excluded: resting but no particle contact
};
BedSelection select_bed(const Frame& f, const ContactGraph& g, double v_still);

// Per particle i: its sample (i and its contacting particles), c_i = small solid volume / solid
// volume of the sample, the sample's solid volume, and u_i = unlike contacts / particle contacts
// (NaN where CN = 0: such particles are never sampled).
struct ParticleSamples {
  std::vector<double> c, volume, unlike;
};
ParticleSamples particle_samples(const Frame& f, const ContactGraph& g, const BinaryMixture& m);

// Sums over the sampled particles of one region. Samples are weighted by the particle's own
// volume w_i, S^2 = sum w_i (c_i - P)^2 / sum w_i: with volume concentrations this makes a fully
// segregated bed give S^2 = P(1 - P) exactly for any P (a plain mean over particles does so only
// at P = 0.5, because the small particles far outnumber the large).
struct MixingSums {
  std::int64_t n = 0;
  double weight = 0; // sum w_i
  double sq_dev = 0; // sum w_i (c_i - P)^2
  double volume = 0; // sum of sample volumes
  double unlike = 0; // sum u_i (a plain mean: a fraction of contacts per particle)
  void add(double c, double w, double sample_volume, double u, double P);
  double s2() const { return sq_dev / weight; }
};

// What a measured well-mixed packing gives (segdem-analyze --reference).
struct MixingReference {
  bool measured = false;
  std::string source;
  double s2 = 0;     // S_ref^2 over its sampled particles
  double unlike = 0; // mean u over them
  std::int64_t n = 0;
};

struct MixingValues {
  std::int64_t n = 0;
  double s2 = 0, psmi = 0, psmi_poole = 0, unlike = 0, unlike_ratio = 0; // NaN when n == 0
};
MixingValues mixing_values(const MixingSums& s, const BinaryMixture& m, const MixingReference& ref);

// Poole's random variance for volume concentrations of a two-size mixture (physics.md 4.1).
double poole_variance(const BinaryMixture& m, double sample_volume);

// Lacey index on a grid of cubes of edge `cell` aligned with the domain's lower corner, from the
// resting particles by centre; cells with fewer than min_particles or under 30 % solid are
// dropped.
struct LaceyResult {
  double index = 0; // NaN when no cell is kept
  double cell = 0;
  std::int64_t cells_used = 0, cells_dropped = 0;
};
LaceyResult lacey_index(const Frame& f, const std::vector<char>& resting, const BinaryMixture& m,
                        const Vec3& domain_lo, double cell, int min_particles);

// Single-number segregation measure of a run: the solid-volume-weighted standard deviation of the
// small volume fraction c_k over annuli k (bins of r/R(h) over the whole bed), divided by its
// largest possible value sqrt(cbar (1 - cbar)): 0 when every annulus has the mean composition,
// 1 when every annulus is of one species. NaN when the bed is empty or of one species.
double segregation_spread(const std::vector<double>& v_small, const std::vector<double>& v_large);

} // namespace segdem::analyze
