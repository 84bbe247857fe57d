// Where the pair pass holds its results does not change a bit: the forces, torques, contact
// counts and history of several passes over a moving mixture are the same when every result
// has its own record for the whole pass (no ring), with the ring sized from the last pass, and
// with a ring so small that it is always full, and with a ring of exactly the most results
// that the last pass held at once. The scene has what the placement must handle:
// more blocks than the window, pairs whose other end is many blocks away (slots out of the
// spatial order), ghosts, and candidates appended after the ordered ones; contacts begin and
// end between passes, so the store hands out and frees history slots too.
#include "physics_helpers.hpp"
#include "segdem/contact/law_registry.hpp"
#include "segdem/contact_store.hpp"
#include "segdem/force_pass.hpp"
#include "segdem/materials.hpp"
#include "segdem/neighbor.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <iterator>
#include <numeric>
#include <random>
#include <vector>

using namespace segdem;

namespace {

constexpr std::size_t kOwned = 6000; // 24 blocks: twice the window
constexpr std::size_t kGhosts = 400;

// The paper's mixture, loosely packed in a long bar (so that slots in x order keep most pairs
// within the window), with a few slots swapped far away and ids unrelated to slots.
Particles mixture(const MaterialTable& m, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double length = 0.6, width = 0.018;
  std::vector<Vec3> x(kOwned + kGhosts);
  for (Vec3& xi : x) xi = Vec3(length * u(rng), width * u(rng), width * u(rng));
  std::sort(x.begin(), x.begin() + kOwned,
            [](const Vec3& l, const Vec3& r) { return l.x() < r.x(); });
  for (int swaps = 0; swaps < 150; ++swaps)
    std::swap(x[rng() % kOwned], x[rng() % kOwned]); // pairs many blocks apart
  // And pairs just inside and just beyond the window: a particle among those 11 to 13 blocks on.
  for (std::size_t q = 0; q < 40; ++q) {
    const std::size_t s = 7 + 61 * q;
    std::swap(x[s], x[s + (q % 2 == 0 ? 12 : 11) * kPairBlock + 97 * (q % 3)]);
  }
  std::vector<ParticleId> ids(x.size());
  std::iota(ids.begin(), ids.end(), ParticleId{11});
  std::shuffle(ids.begin(), ids.end(), rng);
  Particles p;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto sp = static_cast<SpeciesIndex>(rng() % 2);
    const double r = m.species(sp).radius;
    p.push_back(ids[i], sp, r, phys::mass(sp), x[i],
                Vec3(u(rng), u(rng), u(rng)) - Vec3::Constant(0.5),
                Vec3(u(rng), u(rng), u(rng)) * 20.0);
    p.contacts.back() = static_cast<int>(rng() % 5);
  }
  p.n_owned = kOwned;
  return p;
}

// One layout of the pass with its own particles, lists and store.
struct Pass {
  Particles p;
  PairList pairs;
  GatherList gather;
  WallList walls;
  ContactStore store;
  TouchingPairs touch;

  Pass(const Particles& start, const MaterialTable& m, int width, std::size_t ring_limit)
      : p(start), store(width) {
    const double skin = 0.001;
    build_pair_list(p, std::vector<double>(p.size(), 0.5 * skin), 0.5 * skin, m.n_species(), pairs);
    // Every 20th candidate goes behind the ordered ones, as an insertion or a re-listing leaves it.
    PairList ordered, tail;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      (k % 20 == 7 ? tail : ordered).push(pairs.a[k], pairs.b[k], pairs.type[k]);
    pairs = ordered;
    pairs.by_lower_slot = ordered.size();
    for (std::size_t k = 0; k < tail.size(); ++k) pairs.push(tail.a[k], tail.b[k], tail.type[k]);
    build_gather_list(p, pairs, gather);
    walls.offset.assign(p.n_owned + 1, 0);
    store.attach(p, pairs, gather, walls);
    touch.ring_limit = ring_limit;
  }

  void run(const AnyContactLaw& law, const MaterialTable& m, double dt) {
    ForceStats fs;
    std::visit(
        [&](const auto& l) {
          pair_pass(l, m, p, pairs, gather, walls, store, touch, Vec3(0, 0, -9.81), dt,
                    PairKernel::Scalar, fs, [](PairPassPart, const auto& f) { f(); });
        },
        law);
  }
};

bool same_state(const Particles& a, const Particles& b) {
  for (std::size_t i = 0; i < a.n_owned; ++i)
    if (!phys::same_bits(a.f[i], b.f[i]) || !phys::same_bits(a.torque[i], b.torque[i]) ||
        a.contacts[i] != b.contacts[i])
      return false;
  return true;
}

} // namespace

TEST(ResultWindow, WhereResultsAreHeldChangesNoBit) {
  const double dt = 2.25e-5;
  const Scene scene = scenes::paper_scene(dt);
  const MaterialTable m(scene);
  const AnyContactLaw law = make_contact_law(scene.contact);
  const int width = history_size(law);
  ASSERT_GT(width, 0) << "the paper's law keeps tangential history";
  const Particles start = mixture(m, 5u);
  Pass plain(start, m, width, 0), ring(start, m, width, ~std::size_t{0}), full(start, m, width, 64);
  Pass tight(start, m, width, ~std::size_t{0});
  tight.touch.ring_without_margin = true; // no spare record: a result kept too short is lost
  ASSERT_GT(plain.pairs.size(), kOwned) << "a scene this sparse tests little";

  std::mt19937_64 rng(9u);
  std::normal_distribution<double> jitter(0.0, 4e-5);
  std::size_t reused = 0, overflowed = 0, began = 0, ended = 0;
  std::vector<std::int32_t> before;
  for (int pass = 0; pass < 5; ++pass) {
    for (Pass* layout : {&plain, &ring, &full, &tight}) layout->run(law, m, dt);
    SCOPED_TRACE("pass " + std::to_string(pass));
    EXPECT_TRUE(same_state(plain.p, ring.p)) << "the ring sized from the last pass";
    EXPECT_TRUE(same_state(plain.p, full.p)) << "a ring that is always full";
    EXPECT_TRUE(same_state(plain.p, tight.p)) << "a ring without a margin";
    EXPECT_EQ(plain.touch.pair, ring.touch.pair);
    EXPECT_EQ(plain.touch.ring_written, 0u) << "no ring: every result in the overflow";
    if (pass > 0) { // the first pass has no last pass to size the ring from
      EXPECT_GT(ring.touch.ring_written, ring.touch.ring_size) << "the ring was reused";
      EXPECT_LT(ring.touch.result.size(), ring.touch.size()) << "fewer records than contacts";
      EXPECT_GT(full.touch.overflow_end - full.touch.overflow_first(), full.touch.size() / 2);
    }
    reused += ring.touch.ring_written;
    overflowed += ring.touch.overflow_end - ring.touch.overflow_first();
    std::vector<std::int32_t> now = plain.touch.pair;
    std::sort(now.begin(), now.end()); // (the tail comes first in pass order)
    if (pass > 0) {                    // contacts that began and ended since the last pass
      std::vector<std::int32_t> diff;
      std::set_difference(now.begin(), now.end(), before.begin(), before.end(),
                          std::back_inserter(diff));
      began += diff.size();
      diff.clear();
      std::set_difference(before.begin(), before.end(), now.begin(), now.end(),
                          std::back_inserter(diff));
      ended += diff.size();
    }
    before = std::move(now);
    // Move every particle a little: some contacts end, others begin.
    for (std::size_t i = 0; i < start.size(); ++i) {
      const Vec3 step(jitter(rng), jitter(rng), jitter(rng));
      for (Pass* layout : {&plain, &ring, &full, &tight}) layout->p.x[i] += step;
    }
  }
  EXPECT_GT(reused, 0u);
  EXPECT_GT(overflowed, 0u) << "far pairs and the tail go to the overflow";
  EXPECT_GT(began, 20u) << "contacts must begin between passes";
  EXPECT_GT(ended, 20u) << "contacts must end between passes";
  // The history the three stores carried is the same, contact by contact.
  const auto rp = plain.store.records(plain.p, plain.pairs, plain.gather, plain.walls);
  const auto rr = ring.store.records(ring.p, ring.pairs, ring.gather, ring.walls);
  const auto rf = full.store.records(full.p, full.pairs, full.gather, full.walls);
  ASSERT_GT(rp.size(), kOwned / 2);
  ASSERT_EQ(rp.size(), rr.size());
  ASSERT_EQ(rp.size(), rf.size());
  for (std::size_t r = 0; r < rp.size(); ++r)
    for (int h = 0; h < width; ++h) {
      EXPECT_TRUE(phys::same_bits(rp[r].value[h], rr[r].value[h])) << "record " << r;
      EXPECT_TRUE(phys::same_bits(rp[r].value[h], rf[r].value[h])) << "record " << r;
    }
}
