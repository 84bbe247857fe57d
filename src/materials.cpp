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
