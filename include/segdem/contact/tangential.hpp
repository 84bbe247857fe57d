// Tangential force policies (physics.md 1.4): Off, or the Mindlin-type law of Table 1 with its
// slip limit, tangent-stiffness damping, Coulomb sliding and history truncation.
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/contact/lanes.hpp"
#include "segdem/materials.hpp"

namespace segdem {

struct TangentialOffPolicy {
  static constexpr int kHistory = 0;
  static constexpr GhostFields kReads{};
};

// The history bookkeeping both history springs share (physics.md 1.4, rule 1): the stored
// displacement rotated into the current tangent plane (optionally rescaled to its old length),
// then u_t dt added.
template <class T>
SEGDEM_LANE_INLINE Vec3T<T> advance_history(const T* h, const Vec3T<T>& n, const Vec3T<T>& u_t,
                                            double dt, bool rescale) {
  Vec3T<T> delta_t{h[0], h[1], h[2]};
  const T old_len2 = dot(delta_t, delta_t);
  delta_t = delta_t - dot(delta_t, n) * n;
  if (rescale) {
    const T len2 = dot(delta_t, delta_t);
    const auto both = (old_len2 > T(0.0)) && (len2 > T(0.0));
    delta_t = select(both, lane_sqrt(old_len2 / select(both, len2, T(1.0))) * delta_t, delta_t);
  }
  return delta_t + T(dt) * u_t;
}

struct TangentialMindlinPolicy {
  static constexpr int kHistory = 3; // delta_t, the slip displacement of i relative to j
  static constexpr GhostFields kReads{.velocity = true, .omega = true};

  // Returns the tangential force on i and updates the history `h` (kHistory lanes).
  // `f_cn`, the elastic normal force, scales the Mindlin spring, its damping and (through
  // delta_n) the slip limit delta_t,max, always (physics.md 1.4). `f_limit` >= 0 is the normal
  // force of the Coulomb limit mu f_limit: the sliding force and the safety clip. It is f_cn
  // (Table 1) unless `limit_from_total` (friction_normal = "clamped": f_limit = max(F_n, 0));
  // then the contact also slides as soon as the spring force reaches the limit, and the history
  // is truncated to the displacement whose spring force equals the limit.
  template <class T>
  SEGDEM_LANE_INLINE static Vec3T<T>
  evaluate(const PairConstantsT<T>& c, const Vec3T<T>& n, const Vec3T<T>& u, const T& delta,
           const T& f_cn, const T& f_limit, T* h, double dt, bool rescale, bool limit_from_total) {
    const Vec3T<T> u_t = u - dot(u, n) * n;
    Vec3T<T> delta_t = advance_history(h, n, u_t, dt, rescale);

    const T spring = c.mu * f_cn;   // the Mindlin spring's full-slip force
    const T limit = c.mu * f_limit; // Coulomb force
    const T dt_max = c.slip_ratio * delta;
    const T len = lane_sqrt(dot(delta_t, delta_t));
    const auto zero = len == T(0.0);
    // Where len == 0 the direction is unused (masked below); dividing by 1 there keeps every
    // intermediate finite, so a run with floating-point traps (fp_traps.hpp) stops only on real
    // faults. The same holds for each guarded divisor and root below: the lanes that are kept
    // see the unguarded value, bit for bit. (Divisions are the slowest step of the pass: one
    // reciprocal and products where the same divisor recurs.)
    const Vec3T<T> dir = (T(1.0) / select(zero, T(1.0), len)) * delta_t;

    // Gross sliding: Coulomb force, no damping, history truncated to the slip limit.
    auto sliding = len >= dt_max;
    const Vec3T<T> f_slide = (-limit) * dir;
    Vec3T<T> h_slide = dt_max * dir;

    // Sticking: Mindlin's partial slip with tangent-stiffness damping, then the safety clip
    // (physics.md 1.4.6). Unused where sliding (masked below): the root is taken of max(1 - x, 0)
    // and the slip limit is 1 where it is 0 (mu = 0: every displacement slides).
    const T inv_dt_max = T(1.0) / select(dt_max > T(0.0), dt_max, T(1.0));
    const T x = len * inv_dt_max;
    const T s = lane_sqrt(lane_max(T(1.0) - x, T(0.0)));
    const T one_minus_x_15 = (T(1.0) - x) * s;
    const T f_spring = spring * (T(1.0) - one_minus_x_15);
    const Vec3T<T> f_elastic = (-f_spring) * dir;
    const Vec3T<T> f_damp = ((-c.damp_t) * lane_sqrt(f_cn * s * inv_dt_max)) * u_t;
    Vec3T<T> f = f_elastic + f_damp;
    const T mag2 = dot(f, f);
    const auto clip = mag2 > limit * limit;
    f = select(clip, (limit / lane_sqrt(select(clip, mag2, T(1.0)))) * f, f);

    if (limit_from_total) {
      // The spring reached the Coulomb limit below delta_t,max (the limit is below mu F_cn):
      // slide, and keep the displacement x_c delta_t,max where the spring force equals the
      // limit, 1 - (1 - x_c)^1.5 = r = limit / spring, so that a reversal unloads at once.
      // r >= 1 (the limit at or above mu F_cn) keeps delta_t,max; r = 0 clears the history.
      sliding = sliding || (f_spring >= limit);
      const auto below = limit < spring;
      const T r = select(below, limit / select(below, spring, T(1.0)), T(1.0));
      const T q = T(1.0) - r;
      const T x_c = T(1.0) - lane_cbrt(q * q);
      h_slide = (x_c * dt_max) * dir;
    }

    const auto slides = sliding && !zero;
    f = select(slides, f_slide, f);
    delta_t = select(slides, h_slide, delta_t);
    const Vec3T<T> none{T(0.0), T(0.0), T(0.0)};
    f = select(zero, none, f);
    h[0] = delta_t.x;
    h[1] = delta_t.y;
    h[2] = delta_t.z;
    return f;
  }
};

// The linear history spring of most DEM codes and of the literature (LAMMPS, LIGGGHTS):
// F_t = -k_t delta_t - gamma_t u_t with Mindlin's no-slip stiffness k_t = 8 G* a, a = sqrt(R*
// delta_n), and gamma_t = 2 c_t sqrt(m* k_t), capped at the Coulomb force mu f_limit. There is no
// slip limit delta_t,max: when the cap acts, the history is set to where spring and damping give
// the capped force, delta_t = -(F_t + gamma_t u_t) / k_t. LAMMPS and LIGGGHTS cap with the total
// normal force: here f_limit is F_cn unless friction_normal = "clamped" (max(F_n, 0)).
struct TangentialLinearPolicy {
  static constexpr int kHistory = 3; // delta_t, the tangential displacement of i relative to j
  static constexpr GhostFields kReads{.velocity = true, .omega = true};

  template <class T>
  SEGDEM_LANE_INLINE static Vec3T<T> evaluate(const PairConstantsT<T>& c, const Vec3T<T>& n,
                                              const Vec3T<T>& u, const T& delta, const T& /*f_cn*/,
                                              const T& f_limit, T* h, double dt, bool rescale,
                                              bool /*limit_from_total*/) {
    const Vec3T<T> u_t = u - dot(u, n) * n;
    Vec3T<T> delta_t = advance_history(h, n, u_t, dt, rescale);

    const T k_t = T(8.0) * c.g_eff * lane_sqrt(c.r_eff * delta);
    const T gamma = c.damp_t * lane_sqrt(k_t);
    const Vec3T<T> f_trial = (-k_t) * delta_t - gamma * u_t;
    const T limit = c.mu * f_limit;
    const T mag2 = dot(f_trial, f_trial);
    const auto cap = mag2 > limit * limit;
    // Guarded divisors as in the Mindlin policy: kept lanes see the unguarded values.
    const Vec3T<T> f_cap = (limit / lane_sqrt(select(cap, mag2, T(1.0)))) * f_trial;
    const auto stiff = k_t > T(0.0);
    const Vec3T<T> h_cap = (T(-1.0) / select(stiff, k_t, T(1.0))) * (f_cap + gamma * u_t);
    const Vec3T<T> f = select(cap, f_cap, f_trial);
    delta_t = select(cap && stiff, h_cap, delta_t);
    h[0] = delta_t.x;
    h[1] = delta_t.y;
    h[2] = delta_t.z;
    return f;
  }
};

} // namespace segdem
