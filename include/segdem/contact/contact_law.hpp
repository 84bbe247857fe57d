// ContactLaw<Normal, Tangential, Rolling>: the Table 1 law composed from policies. Each policy
// declares its history width and the ghost fields it reads; the law's history slicing, its
// width and its ghost fields follow from those traits. Off parts compile to nothing. The law is
// one template on the lane type (contact/lanes.hpp): the same text evaluates one contact or a
// batch of four. No virtual calls, no MPI.
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/contact/kinematics.hpp"
#include "segdem/contact/normal.hpp"
#include "segdem/contact/rolling.hpp"
#include "segdem/contact/tangential.hpp"

#include <type_traits>

namespace segdem {

struct LawOptions {
  bool clamp_normal = true;
  bool rescale_history = false;
  // The Coulomb limit (sliding force and safety clip) from max(F_n, 0) instead of F_cn. The
  // Mindlin spring, its damping and the rolling torque use F_cn either way.
  bool friction_uses_clamped = false;
  // The rolling torque from max(F_n, 0) instead of F_cn (contact.rolling.normal_force).
  bool rolling_uses_clamped = false;
  // The rolling torque opposes omega_rel without its twist about n (contact.rolling.remove_twist).
  bool rolling_remove_twist = true;
};

template <class Normal, class Tangential, class Rolling>
struct ContactLaw {
  using NormalPolicy = Normal;
  using TangentialPolicy = Tangential;
  using RollingPolicy = Rolling;
  static constexpr int kHistory = Normal::kHistory + Tangential::kHistory + Rolling::kHistory;
  // Where each policy's history starts within a contact's kHistory doubles.
  static constexpr int kTangentialHistory = Normal::kHistory;
  static constexpr int kRollingHistory = Normal::kHistory + Tangential::kHistory;
  static constexpr GhostFields kGhostReads = Normal::kReads | Tangential::kReads | Rolling::kReads;
  static constexpr bool kTangential = !std::is_same_v<Tangential, TangentialOffPolicy>;
  static constexpr bool kRolling = !std::is_same_v<Rolling, RollingOffPolicy>;
  static_assert(!kRolling || kTangential, "rolling resistance needs tangential friction");
  static_assert(Normal::kHistory == 0 && Rolling::kHistory == 0,
                "history slicing below assumes only the tangential part has history");

  LawOptions options;

  // One contact (T = double) or a batch of them (T = a SIMD pack), one step. `history` points
  // at kHistory values owned by this contact (batch).
  template <class T>
  SEGDEM_LANE_INLINE ContactResultT<T> evaluate(const PairConstantsT<T>& c,
                                                const ContactKinematicsT<T>& k, T* history,
                                                double dt) const {
    const Vec3T<T> zero{T(0.0), T(0.0), T(0.0)};
    ContactResultT<T> r{zero, zero, zero, T(0.0)};
    const T u_n = dot(k.u, k.n);
    const NormalForceT<T> fn = Normal::evaluate(c, k.delta, u_n, options.clamp_normal);
    r.elastic_normal = fn.elastic;
    r.force_i = (-fn.total) * k.n;
    if constexpr (kTangential) {
      // A tensile total (clamp_normal = false) never drives friction: max(F_n, 0).
      const T f_limit = options.friction_uses_clamped ? lane_max(fn.total, T(0.0)) : fn.elastic;
      const Vec3T<T> f_t = Tangential::evaluate(
          c, k.n, k.u, k.delta, fn.elastic, f_limit, history + kTangentialHistory, dt,
          options.rescale_history, options.friction_uses_clamped);
      r.force_i = r.force_i + f_t;
      const Vec3T<T> nxf = cross(k.n, f_t); // T_i = r_i x F_t, T_j = r_j x (-F_t), r_j = -arm_j n
      r.torque_i = k.arm_i * nxf;
      r.torque_j = k.arm_j * nxf;
    }
    if constexpr (kRolling) {
      const T f_roll = options.rolling_uses_clamped ? lane_max(fn.total, T(0.0)) : fn.elastic;
      const Vec3T<T> m =
          Rolling::evaluate(c, k.n, k.w_rel, f_roll, dt, k.n_roll, options.rolling_remove_twist);
      r.torque_i = r.torque_i + m;
      r.torque_j = r.torque_j - m;
    }
    return r;
  }

  // One contact with Eigen vectors (tests, tools): the same arithmetic as above.
  ContactResult evaluate(const PairConstants& c, const ContactKinematics& k, double* history,
                         double dt) const {
    const ContactKinematicsT<double> kt{lanes(k.n),
                                        k.delta,
                                        lanes(k.u),
                                        lanes(k.w_rel),
                                        k.arm_i,
                                        k.arm_j,
                                        static_cast<double>(k.n_roll)};
    double none[kHistory > 0 ? kHistory : 1] = {};
    const ContactResultT<double> r = evaluate<double>(c, kt, kHistory > 0 ? history : none, dt);
    return {eigen(r.force_i), eigen(r.torque_i), eigen(r.torque_j), r.elastic_normal};
  }
};

} // namespace segdem
