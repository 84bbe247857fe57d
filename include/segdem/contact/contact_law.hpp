// ContactLaw<Normal, Tangential, Rolling>: the Table 1 law composed from policies. Off parts
// compile to nothing; the history width follows from the parts. No virtual calls, no MPI.
#pragma once

#include "segdem/contact/kinematics.hpp"
#include "segdem/contact/normal.hpp"
#include "segdem/contact/rolling.hpp"
#include "segdem/contact/tangential.hpp"

#include <type_traits>

namespace segdem {

struct LawOptions {
  bool clamp_normal = true;
  bool rescale_history = false;
  bool friction_uses_clamped = false; // Coulomb cap and rolling torque from F_n instead of F_cn
};

template <class Normal, class Tangential, class Rolling>
struct ContactLaw {
  using NormalPolicy = Normal;
  using TangentialPolicy = Tangential;
  using RollingPolicy = Rolling;
  static constexpr int kHistory = Tangential::kHistory + Rolling::kHistory;
  static constexpr bool kTangential = !std::is_same_v<Tangential, TangentialOffPolicy>;
  static constexpr bool kRolling = !std::is_same_v<Rolling, RollingOffPolicy>;

  LawOptions options;

  // One contact, one step. `history` points at kHistory doubles owned by this contact.
  ContactResult evaluate(const PairConstants& c, const ContactKinematics& k, double* history,
                         double dt) const {
    ContactResult r;
    const double u_n = k.u.dot(k.n);
    const NormalForce fn = Normal::evaluate(c, k.delta, u_n, options.clamp_normal);
    r.elastic_normal = fn.elastic;
    r.force_i = -fn.total * k.n;
    const double friction_normal = options.friction_uses_clamped ? fn.total : fn.elastic;
    if constexpr (kTangential) {
      const Vec3 f_t = Tangential::evaluate(c, k.n, k.u, k.delta, fn.elastic, friction_normal,
                                            history, dt, options.rescale_history);
      r.force_i += f_t;
      const Vec3 nxf = k.n.cross(f_t); // T_i = r_i x F_t, T_j = r_j x (-F_t), r_j = -arm_j n
      r.torque_i = k.arm_i * nxf;
      r.torque_j = k.arm_j * nxf;
    }
    if constexpr (kRolling) {
      const Vec3 m = Rolling::evaluate(c, k.n, k.w_rel, friction_normal, dt, k.n_roll);
      r.torque_i += m;
      r.torque_j -= m;
    }
    return r;
  }
};

} // namespace segdem
