// Tangential force policies (physics.md 1.4): Off, or the Mindlin-type law of Table 1 with its
// slip limit, tangent-stiffness damping, Coulomb sliding and history truncation.
#pragma once

#include "segdem/materials.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace segdem {

struct TangentialOffPolicy {
  static constexpr int kHistory = 0;
  static Vec3 evaluate(const PairConstants&, const Vec3&, const Vec3&, double, double, double,
                       double*, double, bool) {
    return Vec3::Zero();
  }
};

struct TangentialMindlinPolicy {
  static constexpr int kHistory = 3; // delta_t, the slip displacement of i relative to j

  // Returns the tangential force on i. `f_cap` is the normal force of the Coulomb limit (F_cn,
  // or the clamped total by choice); the damping always uses the elastic F_cn (Table 1).
  static Vec3 evaluate(const PairConstants& c, const Vec3& n, const Vec3& u, double delta,
                       double f_cn, double f_cap, double* history, double dt, bool rescale) {
    Eigen::Map<Vec3> delta_t(history);
    // Rotate the stored displacement into the current tangent plane, then accumulate.
    const double old_len2 = delta_t.squaredNorm();
    delta_t -= delta_t.dot(n) * n;
    if (rescale && old_len2 > 0) {
      const double len2 = delta_t.squaredNorm();
      if (len2 > 0) delta_t *= std::sqrt(old_len2 / len2);
    }
    const Vec3 u_t = u - u.dot(n) * n;
    delta_t += u_t * dt;

    const double limit = c.mu * f_cap; // Coulomb force
    const double dt_max = c.slip_ratio * delta;
    const double len = delta_t.norm();
    if (len == 0) return Vec3::Zero();
    const Vec3 dir = delta_t / len;
    if (len >= dt_max) { // gross sliding: Coulomb force, no damping, truncate the history
      delta_t = dt_max * dir;
      return -limit * dir;
    }
    const double x = len / dt_max;
    const double s = std::sqrt(1.0 - x);
    const double one_minus_x_15 = (1.0 - x) * s;
    const Vec3 f_elastic = -limit * (1.0 - one_minus_x_15) * dir;
    const Vec3 f_damp = -c.damp_t * std::sqrt(f_cn * s / dt_max) * u_t;
    Vec3 f = f_elastic + f_damp;
    const double mag2 = f.squaredNorm();
    if (mag2 > limit * limit) f *= limit / std::sqrt(mag2); // safety clip (physics.md 1.4.6)
    return f;
  }
};

} // namespace segdem
