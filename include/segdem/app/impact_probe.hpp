// Single impacts measured through the engine: one particle of a scene's material and law hits a
// partner particle or a flat wall, and the rebound is measured. It is how `segdem check` and
// tools/accuracy-cost (via segdem-impact) state what a time step costs in per-contact accuracy:
// the same impact at the deck's dt and at a step small enough to be converged. Serial (its own
// MPI_COMM_SELF simulation), so any one rank may call it.
#pragma once

#include "segdem/scene.hpp"

#include <string>
#include <vector>

namespace segdem {

inline constexpr int kImpactWall = -1;

struct ImpactSetup {
  int a = 0;           // species of the moving particle
  int b = kImpactWall; // species of the partner at rest, or kImpactWall for a flat wall
  double speed = 1.0;  // normal approach speed, m/s
  double angle = 0.0;  // from the normal, rad: the tangential speed is speed * tan(angle)
  double dt = 0.0;     // s
  double phase = 0.0;  // first contact falls this fraction of a step after a step boundary
};

struct ImpactMeasure {
  double restitution = 0;  // rebound over approach normal relative speed
  double contact_time = 0; // s, between the interpolated zero crossings of the overlap
  double peak_overlap = 0; // m, the largest sample refined by a parabola
  double energy_loss = 0;  // fraction of the initial kinetic energy (with spin) dissipated
  long steps = 0;          // steps in contact
  bool separated = false;  // the bodies parted within the step budget
};

// The scene supplies species, contact law and wall material; the rest (domain, gravity 0, no
// feed, no walls but the flat one) is set here. Throws std::invalid_argument for a bad setup and
// std::runtime_error for an impact that goes non-finite or would take over 2e6 steps.
ImpactMeasure measure_impact(const Scene& scene, const ImpactSetup& setup);

// Per-contact errors at one dt against a converged step, over contact phases.
struct ContactError {
  std::string label;          // "small-large", "small-wall"
  int a = 0, b = kImpactWall; // species (b: kImpactWall for a wall)
  double restitution = 0;     // converged head-on restitution
  double contact_time = 0;    // converged, s
  double peak_overlap = 0;    // converged, m
  double energy_loss = 0;     // converged energy loss of the oblique impact
  double steps_per_contact = 0;
  bool separated = true; // every impact ended within its step budget (else every figure is NaN)
  bool finer_than_reference = false; // dt <= the converged step: no errors measured (0)
  // Relative errors at dt (signed mean over phases, and the largest magnitude).
  double e_mean = 0, e_worst = 0;
  double tc_mean = 0, tc_worst = 0;
  double overlap_mean = 0, overlap_worst = 0;
  double loss_mean = 0, loss_worst = 0;
};

struct ErrorOptions {
  double speed = 1.0;                        // m/s
  double oblique_angle = 0.7853981633974483; // rad (45 degrees) for the energy loss
  int phases = 4;                            // contact phases 0, 1/n, ... (n - 1)/n
  double converged_fraction = 1.0 / 400.0;   // the converged step, in units of t_R(min)
};

// Every contact type of the scene (pairs a <= b, then each species on a wall if the scene has
// walls), at dt. Throws
// std::runtime_error when an impact cannot be measured (non-finite, or too many steps).
std::vector<ContactError> contact_errors(const Scene& scene, double dt, const ErrorOptions& o);

} // namespace segdem
