// The candidate pair list of a rebuild against a brute-force search over every pair: exactly
// the pairs closer than r_a + r_b + a_a + a_b with at least one owned member, each listed once,
// oriented by id, in ascending lower slot; for mixtures, mixed allowances (a falling stream over
// a still bed), ghosts, ties between species and allowances, lattice positions on bin
// boundaries, and particles far outside the rest.
#include "segdem/neighbor.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <set>
#include <utility>

using namespace segdem;

namespace {

struct Bed {
  Particles p;
  std::vector<double> allow;
  double base = 0;
  int n_species = 0;
};

// n particles of the given radii in a box of edge `box`; the first n_owned owned. A fraction
// `fast` get allowances up to 8x the base (the cap of AllowanceRule keeps them below the cells).
Bed random_scene(std::size_t n, std::size_t n_owned, std::vector<double> radii, double box,
                 double base, double fast, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Bed s;
  s.base = base;
  s.n_species = static_cast<int>(radii.size());
  std::vector<std::int64_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = static_cast<std::int64_t>(k) * 3 + 7;
  std::shuffle(ids.begin(), ids.end(), rng); // ids unrelated to slots
  for (std::size_t k = 0; k < n; ++k) {
    const auto sp = static_cast<SpeciesIndex>(k % radii.size());
    const Vec3 x(box * u(rng), box * u(rng), box * u(rng));
    s.p.push_back(ids[k], sp, radii[sp], 1.0, x, Vec3::Zero(), Vec3::Zero());
    s.allow.push_back(u(rng) < fast ? base * (1 + 7 * u(rng)) : base);
  }
  s.p.n_owned = n_owned;
  return s;
}

using PairSet = std::set<std::pair<std::int32_t, std::int32_t>>;

// Pairs within a relative 1e-12 of their cut, where the search's rounding (from either side) may
// decide either way; they are left out of the comparison.
struct Expected {
  PairSet inside, borderline;
};

Expected brute_force(const Bed& s) {
  Expected out;
  const auto& p = s.p;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (i >= p.n_owned && j >= p.n_owned) continue;
      const double cut = p.radius[i] + p.radius[j] + s.allow[i] + s.allow[j];
      const double d2 = (p.x[i] - p.x[j]).squaredNorm();
      const bool i_first = p.id[i] < p.id[j];
      const std::pair<std::int32_t, std::int32_t> pair(static_cast<std::int32_t>(i_first ? i : j),
                                                       static_cast<std::int32_t>(i_first ? j : i));
      if (std::abs(d2 - cut * cut) <= 1e-12 * cut * cut)
        out.borderline.insert(pair);
      else if (d2 < cut * cut)
        out.inside.insert(pair);
    }
  return out;
}

void expect_matches_brute_force(const Bed& s, bool dense = true) {
  PairList pairs;
  build_pair_list(s.p, s.allow, s.base, s.n_species, pairs);
  const Expected expect = brute_force(s);
  PairSet got;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto a = static_cast<std::size_t>(pairs.a[k]), b = static_cast<std::size_t>(pairs.b[k]);
    EXPECT_LT(s.p.id[a], s.p.id[b]) << "pair " << k << " not oriented by id";
    EXPECT_EQ(pairs.type[k], s.p.species[a] * s.n_species + s.p.species[b]);
    if (k > 0)
      EXPECT_LE(std::min(pairs.a[k - 1], pairs.b[k - 1]), std::min(pairs.a[k], pairs.b[k]))
          << "not in ascending lower slot at " << k;
    EXPECT_TRUE(got.emplace(pairs.a[k], pairs.b[k]).second)
        << "pair (" << pairs.a[k] << ", " << pairs.b[k] << ") listed twice";
  }
  for (const auto& pair : expect.borderline) got.erase(pair);
  EXPECT_EQ(got, expect.inside);
  if (dense) EXPECT_GT(expect.inside.size(), s.p.size() / 4) << "a scene this sparse tests little";
  EXPECT_EQ(pairs.by_lower_slot, pairs.size());
}

} // namespace

TEST(PairList, MonodisperseStillBedMatchesBruteForce) {
  expect_matches_brute_force(random_scene(3000, 3000, {0.001}, 0.03, 0.00025, 0.0, 1));
}

TEST(PairList, BinaryMixtureWithFastParticlesMatchesBruteForce) {
  // The paper's 2 mm / 5 mm mixture; a third of the particles fast.
  expect_matches_brute_force(random_scene(2500, 2500, {0.001, 0.0025}, 0.04, 0.00025, 0.3, 2));
}

TEST(PairList, GhostsPairOnlyWithOwnedParticles) {
  // The last 40 % are ghosts, some fast: ghost-ghost pairs are never listed, ghost-owned ones
  // exactly once whichever side has the larger allowance.
  expect_matches_brute_force(random_scene(3000, 1800, {0.001, 0.0025}, 0.04, 0.00025, 0.2, 3));
}

TEST(PairList, ThreeSpeciesAndEqualFastAllowances) {
  // Several fast particles share one allowance (the tie is broken consistently, each pair once).
  Bed s = random_scene(2000, 1500, {0.0005, 0.001, 0.002}, 0.03, 0.0002, 0.0, 4);
  for (std::size_t i = 0; i < s.allow.size(); i += 3) s.allow[i] = 0.0009;
  expect_matches_brute_force(s);
}

TEST(PairList, LatticeOnBinBoundariesWithTiesAndAnAbsentSpecies) {
  // Two species of equal radius (the tie between species falls to the index) and a third with
  // no particle; a lattice of a quarter of the bin edge (2 (2 r + skin)) from a negative origin,
  // so every fourth particle sits on a bin boundary; every fifth particle fast, all with one
  // allowance (a stream inserted at one speed), across both species.
  const double r = 0.001, base = 0.00025, edge = 2 * (2 * r + 2 * base);
  Bed s;
  s.base = base;
  s.n_species = 3;
  std::int64_t id = 1000;
  for (int z = 0; z < 12; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 12; ++x) {
        const Vec3 pos = Vec3(x, y, z) * (0.25 * edge) - Vec3::Constant(10 * edge);
        const auto sp = static_cast<SpeciesIndex>((x + y + z) % 2);
        s.p.push_back(id--, sp, r, 1.0, pos, Vec3::Zero(), Vec3::Zero());
        s.allow.push_back(s.allow.size() % 5 == 0 ? 3 * base : base);
      }
  s.p.n_owned = s.p.size() - 200; // the last 200 are ghosts
  expect_matches_brute_force(s);
}

TEST(PairList, DistantAndCoincidentParticles) {
  Bed s = random_scene(500, 500, {0.001, 0.0025}, 0.02, 0.00025, 0.1, 5);
  // One particle far from the rest, and two at the very same position.
  s.p.push_back(100000, 0, 0.001, 1.0, Vec3(5.0, -3.0, 9.0), Vec3::Zero(), Vec3::Zero());
  s.p.push_back(100001, 1, 0.0025, 1.0, s.p.x[7], Vec3::Zero(), Vec3::Zero());
  s.allow.push_back(0.00025);
  s.allow.push_back(0.00025);
  s.p.n_owned = s.p.size();
  expect_matches_brute_force(s);
}

TEST(PairList, EmptyAndSingleParticle) {
  Bed s;
  s.base = 0.00025;
  s.n_species = 1;
  expect_matches_brute_force(s, false);
  s.p.push_back(1, 0, 0.001, 1.0, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
  s.p.n_owned = 1;
  s.allow.push_back(s.base);
  expect_matches_brute_force(s, false);
}
