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

// Appends the candidates [k0, k1) that touch now to touch.pair and gives them their history
// from the last pass; returns the touching range they got. Branch-free: about half of the
// candidates touch, without pattern.
inline std::pair<std::size_t, std::size_t>
find_touching_pairs(const Particles& p, const PairList& pairs, std::size_t k0, std::size_t k1,
                    ContactStore& store, TouchingPairs& touch) {
  const std::size_t t0 = touch.pair.size();
  reserve_gently(touch.pair, t0 + (k1 - k0));
  touch.pair.resize(t0 + (k1 - k0));
  std::size_t n = t0;
  for (std::size_t k = k0; k < k1; ++k) {
    const Vec3& xa = p.x[static_cast<std::size_t>(pairs.a[k])];
    const Vec3& xb = p.x[static_cast<std::size_t>(pairs.b[k])];
    const Vec3T<double> d{xb.x() - xa.x(), xb.y() - xa.y(), xb.z() - xa.z()};
    const double r_sum = p.radius[static_cast<std::size_t>(pairs.a[k])] +
                         p.radius[static_cast<std::size_t>(pairs.b[k])];
    // Arithmetic, not a conditional: the compiler turns `touching ? n : -1` into a branch.
    const std::int32_t touching = dot(d, d) < r_sum * r_sum ? 1 : 0;
    touch.pair[n] = static_cast<std::int32_t>(k);
    touch.slot[k] = static_cast<std::int32_t>(n) * touching + (touching - 1);
    n += static_cast<std::size_t>(touching);
  }
  touch.pair.resize(n);
  store.carry_pairs(touch.pair, t0, n);
  if (touch.result.size() < n + 1) { // result[0] stays zero
    reserve_gently(touch.result, n + 1);
    touch.result.resize(n + 1);
  }
  return {t0, n};
}

// Evaluates the touching contacts [first, end) (touching indices) into touch.result.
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
                 store.pair_pass_history(),
                 touch.result[1].force_a.data(),
                 touch.result[1].torque[0].data(),
                 touch.result[1].torque[1].data(),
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
                         const std::vector<WallSpec>& walls, bool rigid_walls, WallList& list,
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
    // alike) and on the undeformed wall surface for a rigid wall.
    kin.arm_i = p.radius[i] - (rigid_walls ? kin.delta : 0.5 * kin.delta);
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

} // namespace segdem
