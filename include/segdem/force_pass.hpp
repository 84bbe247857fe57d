// One force evaluation, in pieces the Simulation puts together: every wall candidate is tested
// and evaluated; the candidate pairs, block by block, are tested once, and the touching ones
// evaluated once in canonical orientation, four at a time where the CPU allows it; after each
// block its owned particles gather their contributions in ascending partner id, then walls in
// deck order, then gravity (design.md 2.3). Templated on the contact law, so the variant is
// visited once per call and Off parts cost nothing. No MPI.
#pragma once

#include "segdem/contact/kinematics.hpp"
#include "segdem/contact/law_registry.hpp"
#include "segdem/contact_lists.hpp"
#include "segdem/contact_store.hpp"
#include "segdem/materials.hpp"
#include "segdem/pair_kernel.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"
#include "segdem/walls.hpp"

#include <algorithm>
#include <string>

namespace segdem {

struct ForceStats {
  double max_overlap_ratio = 0; // max delta / smaller diameter
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
};

// How the touching pairs are evaluated. Both give bitwise the same results.
enum class PairKernel { Scalar, Simd4 };
const char* pair_kernel_name(PairKernel k);
// Simd4 when this build has it and the CPU runs AVX2 (and `prefer_simd`), else Scalar; `note`
// says why when Simd4 was wanted but is not available.
PairKernel choose_pair_kernel(bool prefer_simd, std::string& note);

// The kernel of pair_kernel.hpp one and four contacts at a time, for any law of the registry.
void evaluate_pairs_scalar(const AnyContactLaw& law, PairPassData& d);
void evaluate_pairs_simd4(const AnyContactLaw& law, PairPassData& d);

inline const double* raw(const std::vector<Vec3>& v) {
  return v.data()->data();
}
inline double* raw(std::vector<Vec3>& v) {
  return v.data()->data();
}

// Appends the candidates [k0, k1) that touch now to touch.pair, places their results (see
// TouchingPairs), and tells the store which contacts begin and end; returns the touching range
// they got. `block` is the block of the candidates' lower slots, or -1 for the appended tail
// (every result to the overflow). Branch-free: about half of the candidates touch, without
// pattern.
inline std::pair<std::size_t, std::size_t>
find_touching_pairs(const Particles& p, const PairList& pairs, std::size_t k0, std::size_t k1,
                    std::ptrdiff_t block, ContactStore& store, TouchingPairs& touch) {
  const std::size_t t0 = touch.pair.size();
  reserve_gently(touch.pair, t0 + (k1 - k0));
  touch.pair.resize(t0 + (k1 - k0));
  // The ring records this block may write: those not holding the results of the blocks
  // B - kResultWindow + 1 .. B - 1, which their later gathers still read.
  std::size_t ring_free = 0;
  std::size_t near_below = 0; // a pair is near when its higher slot is a ghost or below this
  if (block >= 0) {
    const auto b = static_cast<std::size_t>(block);
    touch.block_start[b] = touch.ring_written;
    const std::size_t oldest = touch.block_start[b + 1 > kResultWindow ? b + 1 - kResultWindow : 0];
    ring_free = touch.ring_size - (touch.ring_written - oldest);
    near_below = (b + kResultWindow) * kPairBlock;
  }
  // The test, with the arrays in locals: the stores through touch would otherwise make the
  // compiler reload every array's address at each candidate.
  const std::int32_t* const a = pairs.a.data();
  const std::int32_t* const b = pairs.b.data();
  const Vec3* const x = p.x.data();
  const double* const radius = p.radius.data();
  std::int32_t* const touching_out = touch.pair.data();
  std::int32_t* const slot_out = touch.slot.data();
  const std::int32_t* const held = store.width() > 0 ? store.pair_slots() : nullptr;
  std::size_t n = t0;
  for (std::size_t k = k0; k < k1; ++k) {
    const auto ia = static_cast<std::size_t>(a[k]), ib = static_cast<std::size_t>(b[k]);
    const Vec3T<double> d{x[ib].x() - x[ia].x(), x[ib].y() - x[ia].y(), x[ib].z() - x[ia].z()};
    const double r_sum = radius[ia] + radius[ib];
    // Arithmetic, not a conditional: the compiler turns `touching ? n : -1` into a branch.
    const std::size_t touching = dot(d, d) < r_sum * r_sum ? 1 : 0;
    touching_out[n] = static_cast<std::int32_t>(k);
    slot_out[k] = 0; // the zero record; the touching ones get theirs below
    if (held && (held[k] >= 0) != (touching != 0)) [[unlikely]] {
      if (touching) {
        store.pair_begins(k); // (changes no slot but k's: `held` stays valid)
      } else {
        store.pair_ends(k);
      }
    }
    n += touching;
  }
  // Where each touching pair's results go.
  std::size_t ring_used = 0, ring_next = touch.ring_next, overflow = touch.overflow_end;
  std::size_t near = 0;
  const std::size_t ring_size = touch.ring_size, n_owned = p.n_owned;
  for (std::size_t t = t0; t < n; ++t) {
    const auto k = static_cast<std::size_t>(touching_out[t]);
    const auto hi = static_cast<std::size_t>(std::max(a[k], b[k]));
    const std::size_t is_near = (hi >= n_owned) | (hi < near_below);
    const std::size_t to_ring = is_near & (ring_used < ring_free);
    slot_out[k] = static_cast<std::int32_t>(to_ring ? 1 + ring_next : overflow);
    ring_used += to_ring;
    ring_next = ring_next + to_ring == ring_size ? 0 : ring_next + to_ring;
    overflow += to_ring ^ 1;
    near += is_near;
  }
  touch.pair.resize(n);
  touch.overflow_end = overflow;
  touch.make_room(); // (the kernel writes the results, after this)
  touch.ring_next = ring_next;
  touch.ring_written += ring_used;
  if (block >= 0) touch.block_near[static_cast<std::size_t>(block)] = near;
  return {t0, n};
}

// Evaluates the touching contacts [first, end) (touching indices) into their places in
// touch.result.
template <class Law>
void evaluate_pair_range(const Law& law, const MaterialTable& mat, const Particles& p,
                         const PairList& pairs, ContactStore& store, TouchingPairs& touch,
                         std::size_t first, std::size_t end, double dt, PairKernel kernel,
                         ForceStats& stats) {
  if (first >= end) return;
  PairPassData d{raw(p.x),
                 raw(p.v),
                 raw(p.omega),
                 p.radius.data(),
                 p.contacts.data(),
                 pairs.a.data(),
                 pairs.b.data(),
                 pairs.type.data(),
                 touch.pair.data(),
                 first,
                 end,
                 &mat.pair_type(0),
                 dt,
                 store.pair_history(),
                 store.pair_slots(),
                 touch.slot.data(),
                 touch.result[0].force_a.data(),
                 touch.result[0].torque[0].data(),
                 touch.result[0].torque[1].data(),
                 sizeof(PairResult) / sizeof(double),
                 stats.max_overlap_ratio};
  const AnyContactLaw any(law); // the kernels visit the variant once per call
  if (kernel == PairKernel::Simd4) {
    evaluate_pairs_simd4(any, d);
  } else {
    evaluate_pairs_scalar(any, d);
  }
  stats.max_overlap_ratio = d.max_overlap_ratio;
}

// A cross-rank pair counts on its lower id's rank.
inline std::int64_t count_pair_contacts(const Particles& p, const PairList& pairs,
                                        const TouchingPairs& touch) {
  std::int64_t n = 0;
  for (std::int32_t k : touch.pair)
    if (static_cast<std::size_t>(pairs.a[static_cast<std::size_t>(k)]) < p.n_owned) ++n;
  return n;
}

// Blocks of `block` owned particles [i0, i1) with the candidates [k0, k1) of the sorted part
// of the list whose lower slot lies in the block: after them, every contact of the block's
// particles is known (the lower slot of a pair is in the block or before it).
template <class Visit>
void for_each_pair_block(const PairList& pairs, std::size_t n_owned, std::size_t block,
                         Visit visit) {
  std::size_t k = 0;
  for (std::size_t i0 = 0; i0 < n_owned; i0 += block) {
    const std::size_t i1 = std::min(i0 + block, n_owned);
    const std::size_t k0 = k;
    while (k < pairs.by_lower_slot &&
           static_cast<std::size_t>(std::min(pairs.a[k], pairs.b[k])) < i1)
      ++k;
    visit(i0, i1, k0, k);
  }
}

template <class Law>
void compute_wall_forces(const Law& law, const MaterialTable& mat, const Particles& p,
                         const std::vector<WallSpec>& walls, bool arm_full_overlap, WallList& list,
                         ContactStore& store, double dt, ForceStats& stats) {
  // Contact geometry first: it decides which candidates touch (and so hold history).
  list.touching.clear();
  list.normal.clear();
  list.overlap.clear();
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto i = static_cast<std::size_t>(list.particle[k]);
    const auto contact =
        wall_contact(walls[static_cast<std::size_t>(list.wall[k])].shape, p.x[i], p.radius[i]);
    list.slot[k] = -1;
    if (!contact) continue;
    list.slot[k] = static_cast<std::int32_t>(list.touching.size());
    list.touching.push_back(static_cast<std::int32_t>(k));
    list.normal.push_back(contact->n);
    list.overlap.push_back(contact->delta);
  }
  store.select_walls(list.touching);
  list.force.resize(list.touching.size());
  list.torque.resize(list.touching.size());
  for (std::size_t t = 0; t < list.touching.size(); ++t) {
    const auto i =
        static_cast<std::size_t>(list.particle[static_cast<std::size_t>(list.touching[t])]);
    ContactKinematicsT<double> kin;
    kin.n = lanes(list.normal[t]);
    kin.delta = list.overlap[t];
    // The contact point sits mid-overlap for a wall of the particles' material (both deform
    // alike) and on the undeformed wall surface for a rigid wall (contact.wall_arm may choose
    // either for any wall).
    kin.arm_i = p.radius[i] - (arm_full_overlap ? kin.delta : 0.5 * kin.delta);
    kin.arm_j = 0;
    kin.u = lanes(p.v[i]) + cross(kin.arm_i * lanes(p.omega[i]), kin.n);
    kin.w_rel = lanes(p.omega[i]);
    kin.n_roll = static_cast<double>(std::max(1, p.contacts[i]));
    double none[1] = {0.0};
    double* hist = Law::kHistory > 0 ? store.wall_history(t) : none;
    const ContactResultT<double> r =
        law.template evaluate<double>(mat.wall(p.species[i]), kin, hist, dt);
    list.force[t] = eigen(r.force_i);
    list.torque[t] = eigen(r.torque_i);
    ++stats.wall_contacts;
    stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, kin.delta / (2.0 * p.radius[i]));
  }
}

// Sums forces and torques on the owned particles [i0, i1) in the canonical order; counts
// contacts.
void gather_forces(Particles& p, const TouchingPairs& touch, const GatherList& gather,
                   const WallList& walls, const Vec3& gravity, std::size_t i0, std::size_t i1);

// The two parts of the pair pass a caller may time apart.
enum class PairPassPart { Pairs, Gather };

// The pairs of one force pass, after the walls: the candidates an insertion or a re-listing
// appended first (they are outside the blocks' order), then block by block the candidates
// tested, the touching ones evaluated and the block's owned particles gathered while all of it
// is in cache. Neither the blocks nor the kernel's batches nor where the results are held change
// a result: each contact is evaluated on its own, and each particle sums in the canonical order
// of its gather list. `timed(part, f)` runs f, timed as that part.
template <class Law, class Timed>
void pair_pass(const Law& law, const MaterialTable& mat, Particles& p, const PairList& pairs,
               const GatherList& gather, const WallList& walls, ContactStore& store,
               TouchingPairs& touch, const Vec3& gravity, double dt, PairKernel kernel,
               ForceStats& stats, Timed timed) {
  const auto pairs_of = [&](std::size_t k0, std::size_t k1, std::ptrdiff_t block) {
    timed(PairPassPart::Pairs, [&] {
      const auto [t0, t1] = find_touching_pairs(p, pairs, k0, k1, block, store, touch);
      evaluate_pair_range(law, mat, p, pairs, store, touch, t0, t1, dt, kernel, stats);
    });
  };
  touch.begin_pass(pairs.size(), p.n_owned);
  pairs_of(pairs.by_lower_slot, pairs.size(), -1);
  for_each_pair_block(pairs, p.n_owned, kPairBlock,
                      [&](std::size_t i0, std::size_t i1, std::size_t k0, std::size_t k1) {
                        pairs_of(k0, k1, static_cast<std::ptrdiff_t>(i0 / kPairBlock));
                        timed(PairPassPart::Gather,
                              [&] { gather_forces(p, touch, gather, walls, gravity, i0, i1); });
                      });
  stats.pair_contacts = count_pair_contacts(p, pairs, touch);
}

} // namespace segdem
