// What a contact law needs to know about one contact at one instant. Built by the pair and wall
// passes; the law never sees particle arrays, ranks or files.
#pragma once

#include "segdem/types.hpp"

namespace segdem {

// Sign conventions of physics.md 1.1: n points from i to j (or from i's centre to the wall),
// u is the velocity of i relative to j at the contact point, so u.n > 0 while approaching.
struct ContactKinematics {
  Vec3 n;         // unit normal, i -> j
  double delta;   // overlap, > 0
  Vec3 u;         // relative contact-point velocity of i w.r.t. j
  Vec3 w_rel;     // omega_i - omega_j (omega_i for a wall)
  double arm_i;   // distance from i's centre to the contact point
  double arm_j;   // same for j (0 for a wall)
  int n_roll = 1; // contacts sharing the rolling cap (>= 1), physics.md 8.9
};

// What a contact does to its two bodies: the force on i (j gets the exact negation) and the
// torques on i and j.
struct ContactResult {
  Vec3 force_i = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double elastic_normal = 0; // F_cn, for diagnostics
};

} // namespace segdem
