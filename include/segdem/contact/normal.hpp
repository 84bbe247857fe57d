// Normal force policies: Hertz elasticity with or without the Table 1 damping (physics.md 1.2).
#pragma once

#include "segdem/materials.hpp"

#include <cmath>

namespace segdem {

struct NormalForce {
  double elastic; // F_cn >= 0
  double total;   // F_cn + F_dn, clamped at >= 0 when the scene asks
};

struct NormalHertzPolicy {
  static NormalForce evaluate(const PairConstants& c, double delta, double u_n, bool clamp) {
    const double sqrt_delta = std::sqrt(delta);
    const double f_cn = c.hertz_k * delta * sqrt_delta;
    return {f_cn, f_cn};
  }
};

struct NormalHertzDampedPolicy {
  static NormalForce evaluate(const PairConstants& c, double delta, double u_n, bool clamp) {
    const double sqrt_delta = std::sqrt(delta);
    const double f_cn = c.hertz_k * delta * sqrt_delta;
    // F_dn = cn sqrt(C m* E* sqrt(R* delta)) u_n = damp_n delta^(1/4) u_n
    double f_n = f_cn + c.damp_n * std::sqrt(sqrt_delta) * u_n;
    if (clamp && f_n < 0) f_n = 0;
    return {f_cn, f_n};
  }
};

} // namespace segdem
