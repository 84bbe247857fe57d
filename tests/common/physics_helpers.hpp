// Closed forms of physics.md (sections 0-3) and small measuring tools for the analytic physics
// tests. Everything here is computed from the material data of Table 2 and the formulas of the
// reference, never from the engine's MaterialTable, so the tests check the engine against the
// physics rather than against itself.
#pragma once

#include "segdem/particles.hpp"
#include "segdem/scene.hpp"
#include "test_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace segdem::phys {

// Table 2 material.
inline constexpr double kE = 1.0e7;   // Pa
inline constexpr double kNu = 0.3;    // -
inline constexpr double kRho = 900.0; // kg/m^3
inline constexpr double kDS = 0.002;  // small diameter, m (species 0 of paper_scene)
inline constexpr double kDL = 0.005;  // large diameter, m (species 1 of paper_scene)
inline constexpr double kG0 = 9.81;   // m/s^2
inline constexpr double kPiD = 3.14159265358979323846;

inline double radius(int species) {
  return 0.5 * (species == 0 ? kDS : kDL);
}
inline double mass(int species) {
  const double r = radius(species);
  return kRho * 4.0 / 3.0 * kPiD * r * r * r;
}
inline double inertia(int species) {
  return 0.4 * mass(species) * radius(species) * radius(species);
}

// Identical materials (and a wall of the same material): E* = E / (2 (1 - nu^2)).
inline double e_star() {
  return kE / (2.0 * (1.0 - kNu * kNu));
}
// G* = G / (2 (2 - nu)), G = E / (2 (1 + nu)).
inline double g_star() {
  return kE / (2.0 * (1.0 + kNu)) / (2.0 * (2.0 - kNu));
}
// delta_t,max / delta_n = mu (2 - nu) / (2 (1 - nu)).
inline double slip_ratio(double mu) {
  return mu * (2.0 - kNu) / (2.0 * (1.0 - kNu));
}

// Reduced radius and mass of a pair; species -1 is a wall (R, m -> infinity).
inline double r_star(int a, int b) {
  if (b < 0) return radius(a);
  return radius(a) * radius(b) / (radius(a) + radius(b));
}
inline double m_star(int a, int b) {
  if (b < 0) return mass(a);
  return mass(a) * mass(b) / (mass(a) + mass(b));
}

// Hertz: F_cn = K delta^1.5, K = (4/3) E* sqrt(R*); U_n = (2/5) K delta^2.5.
inline double hertz_k(double rs) {
  return 4.0 / 3.0 * e_star() * std::sqrt(rs);
}
inline double hertz_force(double rs, double delta) {
  return hertz_k(rs) * delta * std::sqrt(delta);
}
inline double hertz_energy(double rs, double delta) {
  return 0.4 * hertz_k(rs) * delta * delta * std::sqrt(delta);
}
// Undamped head-on impact at relative normal speed v (physics.md 2).
inline double hertz_delta_max(double ms, double rs, double v) {
  return std::pow(15.0 * ms * v * v / (16.0 * e_star() * std::sqrt(rs)), 0.4);
}
inline double hertz_contact_time(double ms, double rs, double v) {
  return 2.94328 * hertz_delta_max(ms, rs, v) / v;
}
// Damped head-on impact of physics.md 1.3 in its scale-free form: with delta = delta_0 x,
// t = (delta_0 / v) tau, delta_0 = (m* v^2 / K)^(2/5),
//   x'' = -x^1.5 - z x^0.25 x',  z = c_n sqrt(3 C / 4),  x(0) = 0, x'(0) = 1,
// optionally with the total force x^1.5 + z x^0.25 x' clamped at >= 0. Integrated here by RK4
// (step h in tau; the contact lasts tau ~ 3.2-3.8), independently of the engine. Gives the
// restitution e = -x'(tau_c), the duration tau_c and the peak x_max. Unclamped, e has the closed
// form below; the clamped e, tau_c and x_max are printed in physics.md only to 3-4 digits (0.4231,
// 3.678, 3.767, 0.709), which is coarser than what the engine achieves, so the tests use this.
struct ScaledImpact {
  double e = 0, tau_c = 0, x_max = 0;
};
inline ScaledImpact scaled_impact(double cn, int root, bool clamp, double h = 2e-5) {
  const double z = cn * std::sqrt(0.75 * root);
  auto accel = [&](double x, double u) {
    const double xp = x > 0 ? x : 0.0;
    double f = xp * std::sqrt(xp) + z * std::sqrt(std::sqrt(xp)) * u;
    if (clamp && f < 0) f = 0;
    return -f;
  };
  double x = 0, u = 1, tau = 0;
  ScaledImpact r;
  for (long k = 0; k < 100000000; ++k) {
    const double k1x = u, k1u = accel(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = accel(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double un = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (xn <= 0 && tau > 0) { // exit: interpolate the zero crossing (x is nearly linear here)
      const double s = x / (x - xn);
      r.tau_c = tau + s * h;
      r.e = -(u + s * (un - u));
      return r;
    }
    x = xn;
    u = un;
    tau += h;
    r.x_max = std::max(r.x_max, x);
  }
  throw std::runtime_error("scaled_impact: no exit");
}
// delta_0 = (m* v^2 / K)^(2/5), the length scale of scaled_impact.
inline double impact_length(double ms, double rs, double v) {
  return std::pow(ms * v * v / hertz_k(rs), 0.4);
}
// Closed form of physics.md 1.3 (no clamp): e = exp(-pi zeta / sqrt(1 - zeta^2)),
// zeta = c_n sqrt(3 C / 20).
inline double restitution_closed_form(double cn, int root) {
  const double zeta = cn * std::sqrt(3.0 * root / 20.0);
  return zeta >= 1 ? 0.0 : std::exp(-kPiD * zeta / std::sqrt(1.0 - zeta * zeta));
}

// Peak of a sampled curve refined by the parabola through the largest sample and its two
// neighbours (removes the O(dt^2) sampling error of taking the largest sample).
inline double parabolic_peak(double before, double peak, double after) {
  const double curv = before - 2.0 * peak + after;
  if (curv >= 0) return peak;
  return peak - (after - before) * (after - before) / (8.0 * curv);
}

// Static overlap of a sphere pressed on a same-material wall by a normal load F.
inline double static_overlap(int species, double load) {
  return std::pow(load / hertz_k(radius(species)), 2.0 / 3.0);
}

// Index of the particle with the given id among the owned particles.
inline std::size_t find_id(const Particles& p, ParticleId id) {
  for (std::size_t i = 0; i < p.n_owned; ++i)
    if (p.id[i] == id) return i;
  throw std::runtime_error("particle id not found");
}

// Least-squares straight line y = a + b t.
struct LineFit {
  double intercept = 0, slope = 0;
  double at(double t) const { return intercept + slope * t; }
};
inline LineFit fit_line(const std::vector<double>& t, const std::vector<double>& y) {
  const double n = static_cast<double>(t.size());
  double st = 0, sy = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    st += t[k];
    sy += y[k];
  }
  const double tm = st / n, ym = sy / n;
  double stt = 0, sty = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    stt += (t[k] - tm) * (t[k] - tm);
    sty += (t[k] - tm) * (y[k] - ym);
  }
  LineFit f;
  f.slope = sty / stt;
  f.intercept = ym - f.slope * tm;
  return f;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}
inline bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

// A quiet single-particle or two-particle scene in a box of the given extent: paper material,
// no gravity, the given step. The cell edge is widened so that long boxes stay cheap.
inline Scene box_scene(double dt, const Vec3& lo, const Vec3& hi, double cell = 0.02) {
  Scene s = scenes::paper_scene(dt, 1.0);
  s.domain_lo = lo;
  s.domain_hi = hi;
  s.neighbor.cell_size = cell;
  return s;
}

} // namespace segdem::phys
