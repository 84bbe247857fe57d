// Material and pair constants: every mixing rule of physics.md section 1 lives here, once.
// Pure functions of the scene; no MPI, no I/O.
#pragma once

#include "segdem/scene.hpp"

#include <optional>
#include <vector>

namespace segdem {

// Constants of one contact type (species a with species b, or species a with a wall). Computed
// once at set-up so the per-contact code only multiplies. T is the lane type of the contact law
// (contact/lanes.hpp): a batch of contacts carries one value per lane.
template <class T>
struct PairConstantsT {
  T r_eff{};          // R*
  T m_eff{};          // m*
  T e_eff{};          // E*
  T g_eff{};          // G* (Mindlin)
  T hertz_k{};        // (4/3) E* sqrt(R*): F_cn = hertz_k * delta^1.5
  T damp_n{};         // cn * sqrt(C m* E* sqrt(R*)): F_dn = damp_n * delta^0.25 * u_n
  T mu{};             // sliding friction
  T slip_ratio{};     // delta_t,max / delta_n = mu E*/(4 G*)
  T damp_t{};         // ct * sqrt(6 mu m*): F_dt = damp_t * sqrt(F_cn sqrt(1-x)/dtmax) u_t;
                      // linear spring: 2 ct sqrt(m*), F_dt = damp_t * sqrt(k_t) u_t
  T rolling_length{}; // mu_r, metres
  T i_eff{};          // (1/I_a + 1/I_b)^-1, or I_a for a wall
};
using PairConstants = PairConstantsT<double>;

struct SpeciesConstants {
  double radius = 0;
  double mass = 0;
  double inertia = 0;
  double shear_modulus = 0;
  double rayleigh_time = 0; // pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
};

class MaterialTable {
public:
  explicit MaterialTable(const Scene& scene);

  int n_species() const { return static_cast<int>(species_.size()); }
  const SpeciesConstants& species(int a) const { return species_[a]; }
  const PairConstants& pair(int a, int b) const { return pairs_[a * n_species() + b]; }
  // The same, by the pair-type index a * n_species + b that the pair list stores.
  const PairConstants& pair_type(int type) const { return pairs_[type]; }
  const PairConstants& wall(int a) const { return walls_[a]; }
  // Smallest Rayleigh time over the species: the time-step scale.
  double min_rayleigh_time() const;
  // Undamped Hertz contact duration at normal impact speed v: 2.943 * delta_max / v.
  static double hertz_contact_time(const PairConstants& c, double v);
  // Undamped Hertz peak overlap at normal impact speed v: (15 m* v^2 / (16 E* sqrt R*))^(2/5).
  static double hertz_peak_overlap(const PairConstants& c, double v);

private:
  std::vector<SpeciesConstants> species_;
  std::vector<PairConstants> pairs_; // row-major n x n, symmetric
  std::vector<PairConstants> walls_;
};

// Rayleigh time of one species (LIGGGHTS fix check/timestep/gran form).
double rayleigh_time(const SpeciesSpec& s);
// Normal damping coefficient cn that gives restitution e without the clamp (physics.md 1.3),
// and its inverse, for a damping root C (8 or 6).
double restitution_unclamped(double cn, int damping_root);
double cn_for_restitution_unclamped(double e, int damping_root);
// The same with the normal force clamped at >= 0 (the default law), which has no closed form:
// the scale-free head-on equation of physics.md 1.3 integrated numerically (to ~1e-7), and
// its inverse by bisection over 0 <= cn <= 1 (nullopt when e is out of that range).
double restitution_clamped(double cn, int damping_root);
std::optional<double> cn_for_restitution_clamped(double e, int damping_root);

} // namespace segdem
