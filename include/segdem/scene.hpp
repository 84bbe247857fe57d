// The validated scene: plain structs in SI units, produced by the deck reader (io/deck.hpp) and
// consumed by the engine. The initialisers here serve scenes built in code (tests, tools); a
// deck's defaults are declared with its keys (src/io/deck_keys.cpp), and for the contact law the
// two agree (test_deck_schema checks it). Nothing here parses, talks MPI or touches HDF5. Every
// value in a Scene has been checked, so engine code may rely on it without re-validating.
#pragma once

#include "segdem/types.hpp"

#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace segdem {

struct SpeciesSpec {
  std::string name;
  double diameter = 0;       // m
  double density = 0;        // kg/m^3
  double youngs_modulus = 0; // Pa
  double poisson_ratio = 0;  // -
  double feed_fraction = 0;  // volume fraction of this species in the feed (sums to 1)
};

// Effects on demand: each contact-law part is named in the deck and chosen once at set-up.
enum class NormalModel { Hertz, HertzDamped };
// Linear: the history spring of most DEM codes (k_t = 8 G* a, Coulomb cap; contact/tangential.hpp).
enum class TangentialModel { Off, Mindlin, Linear };
enum class RollingModel { Off, ConstantTorque };
// Which length 0.025 d means for a mixed pair (physics.md 1.5). Walls always use the particle's d.
enum class RollingPairRule { ReducedDiameter, MeanDiameter };
enum class WallMaterial { SameAsParticles, Rigid };
// Normal force used in the Coulomb cap and the rolling torque (physics.md 1.4, 8.2).
enum class FrictionNormal { Elastic, Clamped };
// Lever arm of a wall contact: by the wall material (R - delta rigid, R - delta/2 same), or
// either one whatever the material (an open choice of Table 1, studied in Table B).
enum class WallArm { Material, RMinusDelta, RMinusHalfDelta };

struct ContactSpec {
  NormalModel normal = NormalModel::HertzDamped;
  double cn = 0.3;          // fraction of critical damping (Table 1 form)
  double restitution = 0;   // the restitution a deck asked for instead of cn (cn follows); 0: none
  int damping_root = 8;     // the 8 (or 6) under the square root of Table 1
  bool clamp_normal = true; // total normal force >= 0
  TangentialModel tangential = TangentialModel::Mindlin;
  double ct = 0.3;
  double mu_pp = 0.6;           // sliding friction particle-particle
  double mu_pw = 0.6;           // sliding friction particle-wall
  bool rescale_history = false; // keep |delta_t| when projecting onto the new tangent plane
  FrictionNormal friction_normal = FrictionNormal::Elastic;
  RollingModel rolling = RollingModel::ConstantTorque;
  double rolling_coefficient_pp = 0.025; // mu_r / d for particle pairs
  double rolling_coefficient_pw = 0.025; // mu_r / d for particle-wall
  RollingPairRule rolling_pair_rule = RollingPairRule::ReducedDiameter;
  // The rolling torque's normal force: F_cn, or max(F_n, 0) (physics.md 1.5).
  FrictionNormal rolling_normal = FrictionNormal::Elastic;
  bool rolling_remove_twist = true; // rolling torque from omega_rel minus its twist about n
  WallMaterial wall_material = WallMaterial::SameAsParticles;
  WallArm wall_arm = WallArm::Material;
};

// Whether a wall contact's lever arm is R - delta (else R - delta/2).
inline bool wall_arm_is_full_overlap(const ContactSpec& c) {
  return c.wall_arm == WallArm::RMinusDelta ||
         (c.wall_arm == WallArm::Material && c.wall_material == WallMaterial::Rigid);
}

// Plane through `point` with unit `normal` pointing to the particle side. Optional annulus bounds
// (distance of the contact point from `point` in the plane) make it a disc or a ring.
struct PlaneWall {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double inner_radius = 0;
  double outer_radius = std::numeric_limits<double>::infinity();
};

// Cone frustum around `axis` (unit, pointing up, from the narrow end at `bottom_center`);
// particles live inside. bottom_radius < top_radius is a hopper (apex down).
struct ConeWall {
  Vec3 bottom_center = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double bottom_radius = 0;
  double top_radius = 0;
  double height = 0;
};

// Cylinder around `axis` from `bottom_center`; particles live inside.
struct CylinderWall {
  Vec3 bottom_center = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0;
  double height = 0;
};

using WallShape = std::variant<PlaneWall, ConeWall, CylinderWall>;

struct WallSpec {
  std::string name;
  WallShape shape;
};

enum class InletShape { Circle, Slot };
// Where a fed particle may be placed in the inlet: only its centre inside it (the default, as
// LIGGGHTS and LAMMPS insert; the sphere may reach a radius beyond the inlet's edge), or the
// whole sphere.
enum class FeedPlacement { WholeSphere, Center };
// The order in which an event places the particles it owes: largest first (the default, as
// LIGGGHTS' particledistribution/discrete inserts), or species interleaved in the order the
// volume-fraction tracking draws them (segdem's rule before 2026-12-25). docs/physics.md 6.
enum class FeedOrder { Interleaved, LargestFirst };

// Central charging: particles appear in a prism above the inlet at a mass rate.
struct FeedSpec {
  bool enabled = false;
  InletShape shape = InletShape::Circle;
  Vec3 center = Vec3::Zero(); // centre of the bottom face of the insertion region
  double diameter = 0;        // circle
  double length = 0;          // slot extent along x
  double width = 0;           // slot extent along y
  double region_height = 0;   // vertical extent of the insertion region
  double mass_rate = 0;       // kg/s
  Vec3 velocity = Vec3::Zero();
  double start_time = 0;
  double interval = 0;           // s between insertion events
  std::int64_t target_count = 0; // stop after this many particles (0: no count limit)
  double target_mass = 0;        // stop after this mass (0: no mass limit)
  int max_attempts = 0;          // placement attempts per particle per event
  FeedPlacement placement = FeedPlacement::Center;
  FeedOrder order = FeedOrder::LargestFirst;
};

// One-shot loose random packing of the feed mixture inside the walls, for beds and benchmarks.
struct PackSpec {
  bool enabled = false;
  std::int64_t count = 0;
  Vec3 lo = Vec3::Zero(); // region box; candidates must also clear every wall
  Vec3 hi = Vec3::Zero();
  int max_attempts = 0; // per particle
  Vec3 velocity = Vec3::Zero();
};

// A particle of a saved state loaded by [init] from (read and checked in io/init_state.cpp):
// its species is the deck's index (matched by name), and every value has been validated.
struct InitParticle {
  ParticleId id = 0;
  int species = 0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 omega = Vec3::Zero();
};

// [init] from: start from a saved segdem state (final.h5, snap_NNNNNN.h5 or checkpoint_?.h5).
// Positions, velocities, spins and species only: contact history is not carried.
struct InitSpec {
  bool enabled = false;
  std::string from;      // as written in the deck
  std::string path;      // resolved (relative paths are taken from the deck's directory)
  std::string sha256;    // of the file's bytes; part of the physics fingerprint
  std::string format;    // "segdem-snapshot" or "segdem-checkpoint"
  std::int64_t step = 0; // the step at which the file was written
  std::vector<InitParticle> particles; // in file order
};

// An explicitly placed particle (validation scenes, tests).
struct ParticleSpec {
  int species = 0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 omega = Vec3::Zero();
  // Accept an overlap with earlier explicit particles (tests of the contact law only: two
  // coincident spheres have no contact normal and give NaN).
  bool allow_overlap = false;
};

struct TimeSpec {
  double dt = 0;                // resolved time step, s
  bool dt_auto = false;         // dt was derived as rayleigh_fraction * t_R(min)
  double rayleigh_fraction = 0; // used when dt_auto
  double duration = 0;          // s
  bool allow_large_dt = false;  // opt-in to dt above the stability limit
};

struct NeighborSpec {
  double skin = 0;      // m
  double cell_size = 0; // m; 0: the smallest allowed (largest diameter + skin)
};

struct OutputSpec {
  double progress_interval = 0; // wall-clock seconds between progress lines
  bool final_state = true;
  double snapshot_interval = 0; // sim seconds; 0: no snapshots
  bool snapshot_forces = false; // also write force and torque into snapshots
};

// When checkpoints are written besides the stop triggers (signal, STOP file, walltime, end).
struct CheckpointSpec {
  double interval = 0;      // sim seconds between checkpoints; 0: none on a sim-time schedule
  double wall_interval = 0; // wall seconds between checkpoints; 0: none on a wall schedule
};

// Load rebalancing (design.md 2.2): every check_every steps the per-rank work is measured; above
// threshold (and when the predicted gain outweighs the cost) the cell -> rank map is recomputed.
// Ownership only: results are bitwise the same whatever the map.
enum class BalanceMethod { Static, Sfc, Metis };

struct BalanceSpec {
  // Static here, so scenes built in code keep the fixed slabs unless they ask; a deck's default
  // is metis (declared with the key, src/io/deck_keys.cpp).
  BalanceMethod method = BalanceMethod::Static;
  double threshold = 1.10;         // max/mean per-rank work that triggers a repartition
  std::int64_t check_every = 100;  // steps between imbalance measurements
  std::int64_t min_interval = 500; // steps at least between two repartitions
  // Weigh the predicted gain against the measured cost of a rebalance; false repartitions
  // whenever the threshold is passed and the new map is better (tests, method comparisons).
  bool cost_check = true;
};

struct Scene {
  std::string name;
  std::uint64_t seed = 0;
  Vec3 domain_lo = Vec3::Zero();
  Vec3 domain_hi = Vec3::Zero();
  Vec3 gravity = Vec3::Zero();
  std::vector<SpeciesSpec> species;
  ContactSpec contact;
  std::vector<WallSpec> walls;
  FeedSpec feed;
  PackSpec pack;
  InitSpec init;
  std::vector<ParticleSpec> particles;
  TimeSpec time;
  NeighborSpec neighbor;
  OutputSpec output;
  CheckpointSpec checkpoint;
  BalanceSpec balance;
  std::string source_path;   // the deck file
  std::string resolved_toml; // the deck with every default filled in, for logs and snapshots
  std::vector<std::string> warnings; // accepted but questionable choices, printed at start-up
};

// The edge of the cells the engine tiles the domain with (engine_grid): neighbor.cell_size if
// set, else the largest diameter + skin, or 1.5 x the largest diameter + skin when a feed pours
// particles in. The cell edge caps how far a fast particle may move between list updates
// (AllowanceRule): with the smallest cells a falling large particle gets half the skin and
// forces an update every ~7 steps of the paper's feed. Wider cells cost a thicker ghost layer
// (more halo traffic, not more pairs): on the stream scene at 2 ranks 1.5 d (8 mm) halves the
// ghosts of 2 d (3,150 against 6,180) and the halo refresh (2.6 against 4.8 ns per
// particle-step) for 13 % more list updates, the same wall time within the noise; the thinner
// layer is what counts at many ranks (docs/scaling.md). Never below the largest diameter + skin.
inline double cell_edge(const Scene& s) {
  double d_max = 0;
  for (const SpeciesSpec& sp : s.species) d_max = d_max > sp.diameter ? d_max : sp.diameter;
  const double smallest = d_max + s.neighbor.skin;
  const double automatic = (s.feed.enabled ? 1.5 : 1) * d_max + s.neighbor.skin;
  const double edge = s.neighbor.cell_size > 0 ? s.neighbor.cell_size : automatic;
  return edge > smallest ? edge : smallest;
}

} // namespace segdem
