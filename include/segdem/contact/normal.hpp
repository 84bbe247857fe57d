// Normal force policies: Hertz elasticity with or without the Table 1 damping (physics.md 1.2).
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/contact/lanes.hpp"
#include "segdem/materials.hpp"

namespace segdem {

template <class T>
struct NormalForceT {
  T elastic; // F_cn >= 0
  T total;   // F_cn + F_dn, clamped at >= 0 when the scene asks
};

struct NormalHertzPolicy {
  static constexpr int kHistory = 0;
  static constexpr GhostFields kReads{}; // positions only
  template <class T>
  SEGDEM_LANE_INLINE static NormalForceT<T> evaluate(const PairConstantsT<T>& c, const T& delta,
                                                     const T& u_n, bool clamp) {
    const T f_cn = c.hertz_k * delta * lane_sqrt(delta);
    return {f_cn, f_cn};
  }
};

struct NormalHertzDampedPolicy {
  static constexpr int kHistory = 0;
  static constexpr GhostFields kReads{.velocity = true};
  template <class T>
  SEGDEM_LANE_INLINE static NormalForceT<T> evaluate(const PairConstantsT<T>& c, const T& delta,
                                                     const T& u_n, bool clamp) {
    const T sqrt_delta = lane_sqrt(delta);
    const T f_cn = c.hertz_k * delta * sqrt_delta;
    // F_dn = cn sqrt(C m* E* sqrt(R* delta)) u_n = damp_n delta^(1/4) u_n
    T f_n = f_cn + c.damp_n * lane_sqrt(sqrt_delta) * u_n;
    if (clamp) f_n = select(f_n < T(0.0), T(0.0), f_n);
    return {f_cn, f_n};
  }
};

} // namespace segdem
