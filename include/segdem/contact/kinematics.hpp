// What a contact law needs to know about one contact at one instant. Built by the pair and wall
// passes; the law never sees particle arrays, ranks or files.
#pragma once

#include "segdem/contact/lanes.hpp"
#include "segdem/types.hpp"

namespace segdem {

// Sign conventions of physics.md 1.1: n points from i to j (or from i's centre to the wall),
// u is the velocity of i relative to j at the contact point, so u.n > 0 while approaching.
// T is the lane type (contact/lanes.hpp).
template <class T>
struct ContactKinematicsT {
  Vec3T<T> n;     // unit normal, i -> j
  T delta;        // overlap, > 0
  Vec3T<T> u;     // relative contact-point velocity of i w.r.t. j
  Vec3T<T> w_rel; // omega_i - omega_j (omega_i for a wall)
  T arm_i;        // distance from i's centre to the contact point
  T arm_j;        // same for j (0 for a wall)
  T n_roll;       // contacts sharing the rolling cap (>= 1), physics.md 8.9
};

// What a contact does to its two bodies: the force on i (j gets the exact negation) and the
// torques on i and j.
template <class T>
struct ContactResultT {
  Vec3T<T> force_i;
  Vec3T<T> torque_i;
  Vec3T<T> torque_j;
  T elastic_normal; // F_cn, for diagnostics
};

// The same with Eigen vectors, for one contact: the interface of tests and tools.
struct ContactKinematics {
  Vec3 n;
  double delta;
  Vec3 u;
  Vec3 w_rel;
  double arm_i;
  double arm_j;
  int n_roll = 1;
};

struct ContactResult {
  Vec3 force_i = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double elastic_normal = 0;
};

inline Vec3T<double> lanes(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Vec3 eigen(const Vec3T<double>& v) {
  return Vec3(v.x, v.y, v.z);
}

} // namespace segdem
