// One force evaluation: every candidate pair and wall contact is computed once, in canonical
// orientation, then each owned particle gathers its contributions in ascending partner id, then
// walls in deck order, then gravity (design.md 2.3). Templated on the contact law, so the
// variant is visited once per pass and Off parts cost nothing. No MPI.
#pragma once

#include "segdem/contact/kinematics.hpp"
#include "segdem/contact_lists.hpp"
#include "segdem/materials.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"
#include "segdem/walls.hpp"

#include <algorithm>
#include <cmath>

namespace segdem {

struct ForceStats {
  double max_overlap_ratio = 0; // max delta / smaller diameter
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
};

template <class Law>
void compute_pair_forces(const Law& law, const MaterialTable& mat, const Particles& p,
                         PairList& pairs, double dt, ForceStats& stats) {
  constexpr int H = Law::kHistory;
  pairs.force_a.clear();
  pairs.torque_a.clear();
  pairs.torque_b.clear();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto a = static_cast<std::size_t>(pairs.a[k]), b = static_cast<std::size_t>(pairs.b[k]);
    const Vec3 d = p.x[b] - p.x[a];
    const double r_sum = p.radius[a] + p.radius[b];
    const double dist2 = d.squaredNorm();
    double* hist = H > 0 ? &pairs.history[k * H] : nullptr;
    if (dist2 >= r_sum * r_sum) {
      if (pairs.slot[k] != PairList::kNoHistory) { // the contact ended: so does its history
        for (int h = 0; h < H; ++h) hist[h] = 0.0;
        pairs.slot[k] = PairList::kNoHistory;
      }
      continue;
    }
    const double dist = std::sqrt(dist2);
    ContactKinematics kin;
    kin.n = d / dist;
    kin.delta = r_sum - dist;
    kin.arm_i = p.radius[a] - 0.5 * kin.delta;
    kin.arm_j = p.radius[b] - 0.5 * kin.delta;
    kin.u = p.v[a] - p.v[b] + (kin.arm_i * p.omega[a] + kin.arm_j * p.omega[b]).cross(kin.n);
    kin.w_rel = p.omega[a] - p.omega[b];
    kin.n_roll = std::max(1, std::max(p.contacts[a], p.contacts[b]));
    const PairConstants& c = mat.pair_type(pairs.type[k]);
    const ContactResult r = law.evaluate(c, kin, hist, dt);
    pairs.slot[k] = static_cast<std::int32_t>(pairs.force_a.size());
    pairs.force_a.push_back(r.force_i);
    pairs.torque_a.push_back(r.torque_i);
    pairs.torque_b.push_back(r.torque_j);
    if (a < p.n_owned) ++stats.pair_contacts; // a cross-rank pair counts on its lower id's rank
    stats.max_overlap_ratio =
        std::max(stats.max_overlap_ratio, kin.delta / (2.0 * std::min(p.radius[a], p.radius[b])));
  }
}

template <class Law>
void compute_wall_forces(const Law& law, const MaterialTable& mat, const Particles& p,
                         const std::vector<WallSpec>& walls, bool rigid_walls, WallList& list,
                         double dt, ForceStats& stats) {
  constexpr int H = Law::kHistory;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto i = static_cast<std::size_t>(list.particle[k]);
    double* hist = H > 0 ? &list.history[k * H] : nullptr;
    const auto contact = wall_contact(walls[list.wall[k]].shape, p.x[i], p.radius[i]);
    if (!contact) {
      list.touching[k] = 0;
      for (int h = 0; h < H; ++h) hist[h] = 0.0;
      continue;
    }
    ContactKinematics kin;
    kin.n = contact->n;
    kin.delta = contact->delta;
    // The contact point sits mid-overlap for a wall of the particles' material (both deform
    // alike) and on the undeformed wall surface for a rigid wall.
    kin.arm_i = p.radius[i] - (rigid_walls ? kin.delta : 0.5 * kin.delta);
    kin.arm_j = 0;
    kin.u = p.v[i] + (kin.arm_i * p.omega[i]).cross(kin.n);
    kin.w_rel = p.omega[i];
    kin.n_roll = std::max(1, p.contacts[i]);
    const ContactResult r = law.evaluate(mat.wall(p.species[i]), kin, hist, dt);
    list.touching[k] = 1;
    list.force[k] = r.force_i;
    list.torque[k] = r.torque_i;
    ++stats.wall_contacts;
    stats.max_overlap_ratio = std::max(stats.max_overlap_ratio, kin.delta / (2.0 * p.radius[i]));
  }
}

// Sums forces and torques on owned particles in the canonical order; counts contacts.
void gather_forces(Particles& p, const PairList& pairs, const GatherList& gather,
                   const WallList& walls, const Vec3& gravity);

} // namespace segdem
