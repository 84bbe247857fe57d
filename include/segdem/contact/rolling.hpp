// Rolling resistance policies (physics.md 1.5): Off, or the constant directional torque
// M = -mu_r F_cn w_hat with the cap that keeps one step from reversing the relative rotation.
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/contact/lanes.hpp"
#include "segdem/materials.hpp"

namespace segdem {

struct RollingOffPolicy {
  static constexpr int kHistory = 0;
  static constexpr GhostFields kReads{};
};

struct RollingConstantTorquePolicy {
  static constexpr int kHistory = 0;
  static constexpr GhostFields kReads{.omega = true, .contacts = true};
  // Torque on i (j gets the negation). w_rel = omega_i - omega_j.
  template <class T>
  SEGDEM_LANE_INLINE static Vec3T<T> evaluate(const PairConstantsT<T>& c, const Vec3T<T>& n,
                                              const Vec3T<T>& w_rel, const T& f_normal, double dt,
                                              const T& n_roll, bool remove_twist = true) {
    const Vec3T<T> w_t = remove_twist ? w_rel - dot(w_rel, n) * n : w_rel;
    const T w_mag = lane_sqrt(dot(w_t, w_t));
    const T cap = w_mag * c.i_eff / (T(dt) * n_roll);
    const T m = lane_min(c.rolling_length * f_normal, cap);
    const auto still = w_mag == T(0.0); // no relative rolling, no torque (divisor guarded)
    const Vec3T<T> torque = (-m / select(still, T(1.0), w_mag)) * w_t;
    const Vec3T<T> zero{T(0.0), T(0.0), T(0.0)};
    return select(still, zero, torque);
  }
};

} // namespace segdem
