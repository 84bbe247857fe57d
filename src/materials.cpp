#include "segdem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segdem {

double rayleigh_time(const SpeciesSpec& s) {
  const double g = s.youngs_modulus / (2.0 * (1.0 + s.poisson_ratio));
  const double r = 0.5 * s.diameter;
  return kPi * r * std::sqrt(s.density / g) / (0.1631 * s.poisson_ratio + 0.8766);
}

double restitution_unclamped(double cn, int damping_root) {
  const double zeta = cn * std::sqrt(3.0 * damping_root / 20.0);
  if (zeta >= 1.0) return 0.0;
  return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
}

double cn_for_restitution_unclamped(double e, int damping_root) {
  const double l = std::log(e);
  const double zeta = -l / std::sqrt(kPi * kPi + l * l);
  return zeta / std::sqrt(3.0 * damping_root / 20.0);
}

// x'' = -max(0, x^1.5 + z x^0.25 x'), x(0) = 0, x'(0) = 1 (physics.md 1.3), by classical RK4
// in the scale-free time; e = -x' where x returns to 0 (linear interpolation within the step).
double restitution_clamped(double cn, int damping_root) {
  const double z = cn * std::sqrt(0.75 * damping_root);
  const auto accel = [z](double x, double v) {
    const double xp = x > 0 ? x : 0;
    const double f = xp * std::sqrt(xp) + z * std::sqrt(std::sqrt(xp)) * v;
    return f > 0 ? -f : 0.0;
  };
  constexpr double h = 2e-5;
  double x = 0, v = 1;
  for (int i = 0; i < 10'000'000; ++i) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double x_next = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double v_next = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && x_next <= 0) {
      const double s = x / (x - x_next); // where x crosses 0 within the step
      return -(v + s * (v_next - v));
    }
    x = x_next, v = v_next;
  }
  return 0; // never separated (not reached for 0 <= cn <= 1)
}

std::optional<double> cn_for_restitution_clamped(double e, int damping_root) {
  double lo = 0, hi = 1; // e falls as cn rises
  if (!(e <= 1) || e < restitution_clamped(hi, damping_root)) return std::nullopt;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (restitution_clamped(mid, damping_root) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

double shear_modulus(const SpeciesSpec& s) {
  return s.youngs_modulus / (2.0 * (1.0 + s.poisson_ratio));
}

// Contact of species a and b, both deformable (physics.md 1.1).
PairConstants make_pair(const Scene& sc, const SpeciesSpec& a, const SpeciesSpec& b,
                        const SpeciesConstants& ca, const SpeciesConstants& cb) {
  const ContactSpec& law = sc.contact;
  PairConstants p;
  p.r_eff = ca.radius * cb.radius / (ca.radius + cb.radius);
  p.m_eff = ca.mass * cb.mass / (ca.mass + cb.mass);
  p.e_eff = 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                   (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  p.g_eff =
      1.0 / ((2 - a.poisson_ratio) / shear_modulus(a) + (2 - b.poisson_ratio) / shear_modulus(b));
  p.mu = law.mu_pp;
  const double d_mixed = law.rolling_pair_rule == RollingPairRule::ReducedDiameter
                             ? 4.0 * p.r_eff
                             : 0.5 * (a.diameter + b.diameter);
  p.rolling_length = law.rolling_coefficient_pp * d_mixed;
  p.i_eff = 1.0 / (1.0 / ca.inertia + 1.0 / cb.inertia);
  return p;
}

// Contact of species a with a wall: R_j, m_j -> infinity (physics.md 1.6).
PairConstants make_wall(const Scene& sc, const SpeciesSpec& a, const SpeciesConstants& ca) {
  const ContactSpec& law = sc.contact;
  PairConstants p;
  p.r_eff = ca.radius;
  p.m_eff = ca.mass;
  const double nu = a.poisson_ratio;
  const double e_star_same = a.youngs_modulus / (2.0 * (1 - nu * nu));
  const double g_star_same = shear_modulus(a) / (2.0 * (2 - nu));
  const bool rigid = law.wall_material == WallMaterial::Rigid;
  p.e_eff = rigid ? 2.0 * e_star_same : e_star_same;
  p.g_eff = rigid ? 2.0 * g_star_same : g_star_same;
  p.mu = law.mu_pw;
  p.rolling_length = law.rolling_coefficient_pw * a.diameter;
  p.i_eff = ca.inertia;
  return p;
}

void finish(const ContactSpec& law, PairConstants& p) {
  p.hertz_k = 4.0 / 3.0 * p.e_eff * std::sqrt(p.r_eff);
  const double cn = law.normal == NormalModel::HertzDamped ? law.cn : 0.0;
  p.damp_n = cn * std::sqrt(law.damping_root * p.m_eff * p.e_eff * std::sqrt(p.r_eff));
  p.slip_ratio = p.mu * p.e_eff / (4.0 * p.g_eff);
  // Both: c_t times critical damping 2 sqrt(m* k_t) of the tangent stiffness (physics.md 1.4).
  p.damp_t = law.tangential == TangentialModel::Linear ? 2.0 * law.ct * std::sqrt(p.m_eff)
                                                       : law.ct * std::sqrt(6.0 * p.mu * p.m_eff);
  if (law.rolling == RollingModel::Off) p.rolling_length = 0;
}

} // namespace

MaterialTable::MaterialTable(const Scene& scene) {
  for (const SpeciesSpec& s : scene.species) {
    SpeciesConstants c;
    c.radius = 0.5 * s.diameter;
    c.mass = s.density * 4.0 / 3.0 * kPi * c.radius * c.radius * c.radius;
    c.inertia = 0.4 * c.mass * c.radius * c.radius;
    c.shear_modulus = shear_modulus(s);
    c.rayleigh_time = rayleigh_time(s);
    species_.push_back(c);
  }
  const int n = n_species();
  pairs_.resize(static_cast<std::size_t>(n * n));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      PairConstants p =
          make_pair(scene, scene.species[a], scene.species[b], species_[a], species_[b]);
      finish(scene.contact, p);
      pairs_[a * n + b] = p;
    }
    PairConstants w = make_wall(scene, scene.species[a], species_[a]);
    finish(scene.contact, w);
    walls_.push_back(w);
  }
}

double MaterialTable::min_rayleigh_time() const {
  double t = std::numeric_limits<double>::infinity();
  for (const SpeciesConstants& s : species_) t = std::min(t, s.rayleigh_time);
  return t;
}

double MaterialTable::hertz_peak_overlap(const PairConstants& c, double v) {
  return std::pow(15.0 * c.m_eff * v * v / (16.0 * c.e_eff * std::sqrt(c.r_eff)), 0.4);
}

double MaterialTable::hertz_contact_time(const PairConstants& c, double v) {
  return 2.94328 * hertz_peak_overlap(c, v) / v;
}

} // namespace segdem
