// Rolling resistance policies (physics.md 1.5): Off, or the constant directional torque
// M = -mu_r F_cn w_hat with the cap that keeps one step from reversing the relative rotation.
#pragma once

#include "segdem/materials.hpp"

#include <algorithm>
#include <cmath>

namespace segdem {

struct RollingOffPolicy {
  static constexpr int kHistory = 0;
  static Vec3 evaluate(const PairConstants&, const Vec3&, const Vec3&, double, double, int) {
    return Vec3::Zero();
  }
};

struct RollingConstantTorquePolicy {
  static constexpr int kHistory = 0;
  // Torque on i (j gets the negation). w_rel = omega_i - omega_j.
  static Vec3 evaluate(const PairConstants& c, const Vec3& n, const Vec3& w_rel, double f_normal,
                       double dt, int n_roll) {
    const Vec3 w_t = w_rel - w_rel.dot(n) * n; // twisting part removed
    const double w_mag = w_t.norm();
    if (w_mag == 0) return Vec3::Zero();
    const double cap = w_mag * c.i_eff / (dt * n_roll);
    const double m = std::min(c.rolling_length * f_normal, cap);
    return (-m / w_mag) * w_t;
  }
};

} // namespace segdem
