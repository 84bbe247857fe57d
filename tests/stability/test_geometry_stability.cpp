// Hard cases of contact geometry (issue #11, H7 and H8), with the default contact law:
//  H7  size-ratio trapping (the artefact of Vyas et al. 2025, LAMMPS PR #4351; ARCHITECTURE.md
//      leaves it open): a small sphere (species 0, 2 mm) passes through the gap between two large
//      ones (5 mm) that stand still. The engine has no fixed particles, so the large spheres are
//      made very heavy (density x 1e6: they move less than 1e-11 m while the overlaps are
//      microns).
//      Two ways of driving the small one:
//       - ballistic: no gravity, the small sphere thrown at the gap (paper material; the heavy
//         spheres keep the paper's E, so E*, G* and R* of the pair are the paper's small-large
//         ones and m* is the small mass);
//       - under gravity: the heavy spheres rest on a floor, so they are also made stiff (E x 1e6;
//         their weight then sinks them 1.4 um into it). The small sphere's E is halved, so that
//         its contact with a (now rigid) large sphere has the paper's E* and G* again. It is
//         released on the shoulder of one large sphere and rolls off it into the gap (a long
//         contact whose normal turns, the situation of the artefact), or dropped into the gap.
//      Two gap widths: 40 um wider than the small diameter (the small sphere grazes both large
//      ones, overlaps 4-9 um) and 2 um narrower (it must squeeze through, 1 um on each side; 8 um
//      narrower for one threshold).
//      Each run is repeated on a dt ladder 2.25e-5 s (the paper's) / 4^k, k = 0..4; the smallest
//      step is the reference. The outcome (passed, trapped or thrown back), the exit velocity, its
//      direction and the exit time at the paper's step must match the reference within a measured
//      tolerance, and the rung before the reference must agree with it closely (convergence).
//      In the narrow gap a slow sphere is trapped (friction holds it wedged; that is physics, the
//      same at every step); the speed, or drop height, above which it passes is found by
//      bisection at the paper's step and at the reference: whatever passes at dt -> 0 must pass
//      at the paper's step. (At twice the paper's step all three H7 tests fail: exit velocities
//      off by 4 % and 16 %, and a threshold 1.8e-4 above the reference's.)
//  H8  wall edges and junctions, in the hopper of decks/hopper-demo.toml (cone 6 -> 45 mm over
//      60 mm, closed by an outlet plate of radius 12 mm; the bin cylinder above is not reached):
//      (a) a sphere rolls slowly down the cone face and over the outlet's rim (the plate taken
//          away, as for discharge): face -> rim -> free. The wall force, sampled every step, must
//          not jump: its largest step-to-step change is bounded (relative to m g), and it shrinks
//          in proportion to dt (4x for a 4x smaller step), which a discontinuity would not.
//      (b) a sphere in the corner where the cone meets the outlet plate, placed there or rolled
//          in from 2 mm up the face, comes to rest touching both walls and stays at rest
//          (speed, spin, net force and creep bounds, as H5). Gravity is tilted 10 degrees toward
//          the wall to stand for the lateral push of the bed: with plumb gravity a lone sphere
//          on the plate is pushed off the 57-degree face and rests on the plate alone.
//      (c) the same over the inner edge of a plane annulus (a ring-shaped outlet): a sphere rolls
//          down a plate tilted 10 degrees into its 5 mm hole, face -> edge circle -> free. (Until
//          2026-12-24 a plane had no edge contact: the sphere lost its whole weight in one step,
//          0.997 m g, at any dt.)
// Each test prints what it measured (the worst case), so the bounds come from here.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>
#include <string>
#include <vector>

using namespace segdem;

namespace {

constexpr double kPaperDt = 2.25e-5; // the paper's step
constexpr double kDeckDt = 1e-5;     // decks/hopper-demo.toml
constexpr double kHeavy = 1e6;       // density (and, resting on a floor, E) factor of "fixed"
constexpr double kDeg = 180 / std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// H7

enum class Drive { Ballistic, Gravity };
enum class Fate { Passed, Trapped, Thrown };

const char* fate_name(Fate f) {
  return f == Fate::Passed ? "passed" : f == Fate::Trapped ? "trapped" : "thrown back";
}

// Where the small sphere starts: relative to the middle of the gap, or (shoulder) on top of the
// left large sphere at `angle` from its top toward the gap, just touching.
struct GapRun {
  std::string name;
  Drive drive = Drive::Ballistic;
  double gap = 0; // surface-to-surface distance of the large spheres
  Vec3 start = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  bool shoulder = false;
  double angle = 0; // rad, with shoulder
};

struct Exit {
  Fate fate = Fate::Trapped;
  Vec3 v = Vec3::Zero(); // velocity when crossing the exit plane
  double t = 0;          // time of crossing
  double max_overlap = 0;
  double large_moved = 0; // the larger displacement of the two heavy spheres
};

// Whether a sphere of the small radius at x flying straight at v touches the large sphere at c.
bool reaches(const Vec3& x, const Vec3& v, const Vec3& c) {
  const double t = std::max(0.0, (c - x).dot(v) / v.squaredNorm()); // closest approach
  return (x + t * v - c).norm() < phys::radius(0) + phys::radius(1);
}

// The small sphere's way through the gap at step dt. Ballistic, it has passed (or is thrown
// back) once it flies down (up) on a free path that touches neither large sphere again; under
// gravity, once it is below the exit plane (above the large spheres) touching nothing. It is
// trapped once it has been touching at under 1e-4 m/s for 5 ms, or when the time runs out. (A
// trap is declared early on purpose: without gravity nothing holds the heavy spheres, and a
// wedged sphere pushes them apart at ~2e-5 m/s^2, nanometres by then, microns after 0.7 s.)
Exit pass_gap(const GapRun& c, double dt) {
  const double R = phys::radius(1), r = phys::radius(0);
  Scene s = phys::box_scene(dt, Vec3(-0.01, -0.01, -0.01), Vec3(0.01, 0.01, 0.015), 0.01);
  s.species[1].density *= kHeavy;
  double zc = 0; // height of the large centres (the middle of the gap)
  double z_exit = -(R + r), z_back = R + r, t_max = 0.3;
  if (c.drive == Drive::Gravity) {
    s.gravity = Vec3(0, 0, -phys::kG0);
    s.walls = {scenes::floor_wall(0.0)};
    s.species[1].youngs_modulus *= kHeavy;
    s.species[0].youngs_modulus *= 0.5;
    // Placed at their static overlap on the floor (E* of a same-material wall).
    const double nu = s.species[1].poisson_ratio;
    const double k = 4.0 / 3.0 * s.species[1].youngs_modulus / (2 * (1 - nu * nu)) * std::sqrt(R);
    const double m = s.species[1].density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    zc = R - std::pow(m * phys::kG0 / k, 2.0 / 3.0);
    z_exit = zc - 1.2e-3; // out of reach of both large spheres, above the floor contact
    z_back = zc + R + r + 1e-3;
  } else {
    t_max = 40 * 2 * (R + r) / c.velocity.norm();
  }
  const double X = R + 0.5 * c.gap;
  const Vec3 left(-X, 0, zc), right(X, 0, zc);
  const Vec3 x0 = c.shoulder
                      ? Vec3(left + (R + r + 1e-7) * Vec3(std::sin(c.angle), 0, std::cos(c.angle)))
                      : Vec3(Vec3(0, 0, zc) + c.start);
  s.particles = {scenes::particle(1, left), scenes::particle(1, right),
                 scenes::particle(0, x0, c.velocity)};
  Simulation sim(s, Comm());
  Exit o;
  bool touched = false;
  double slow = 0;
  Vec3 x_prev = x0, v_prev = c.velocity;
  const auto max_steps = static_cast<std::int64_t>(t_max / dt);
  for (std::int64_t k = 0; k < max_steps; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    const std::size_t i = phys::find_id(p, 2);
    const std::size_t a = phys::find_id(p, 0), b = phys::find_id(p, 1);
    o.max_overlap = std::max(
        {o.max_overlap, R + r - (p.x[i] - p.x[a]).norm(), R + r - (p.x[i] - p.x[b]).norm()});
    o.large_moved = std::max({o.large_moved, (p.x[a] - left).norm(), (p.x[b] - right).norm()});
    const bool touching = p.contacts[i] > 0;
    touched = touched || touching;
    slow = touching && p.v[i].norm() < 1e-4 ? slow + dt : 0;
    if (slow > 5e-3) return o; // trapped
    if (c.drive == Drive::Ballistic && !touching && (touched || p.x[i].z() < 0) &&
        !reaches(p.x[i], p.v[i], left) && !reaches(p.x[i], p.v[i], right)) {
      // Free flight that touches neither sphere again: the velocity is final. The exit time is
      // that of the crossing of z = -/+(R + r) on this straight path.
      o.fate = p.v[i].z() < 0 ? Fate::Passed : Fate::Thrown;
      o.v = p.v[i];
      o.t = sim.time() + ((o.fate == Fate::Passed ? z_exit : z_back) - p.x[i].z()) / p.v[i].z();
      return o;
    }
    const bool below = p.x[i].z() < z_exit, above = touched && p.x[i].z() > z_back;
    if (c.drive == Drive::Gravity && !touching && (below || above)) {
      o.fate = below ? Fate::Passed : Fate::Thrown;
      const double plane = below ? z_exit : z_back;
      const double f = (x_prev.z() - plane) / (x_prev.z() - p.x[i].z()); // between the steps
      o.v = v_prev + f * (p.v[i] - v_prev);
      o.t = sim.time() - (1 - f) * dt;
      return o;
    }
    x_prev = p.x[i];
    v_prev = p.v[i];
  }
  return o; // out of time, still in the gap: trapped
}

// The ladder: the paper's step / 4^k; the last rung is the reference.
std::vector<double> ladder() {
  std::vector<double> dts;
  for (int k = 0; k <= 4; ++k) dts.push_back(kPaperDt / std::pow(4.0, k));
  return dts;
}

// How far an exit is from the reference's: the velocity difference relative to the reference
// speed, the angle between the two exit directions, the exit-time difference relative to the
// reference time.
struct Mismatch {
  double dv = 0, angle_deg = 0, dt_exit = 0;
  void worst_of(const Mismatch& m) {
    dv = std::max(dv, m.dv);
    angle_deg = std::max(angle_deg, m.angle_deg);
    dt_exit = std::max(dt_exit, m.dt_exit);
  }
};

Mismatch mismatch(const Exit& a, const Exit& ref) {
  Mismatch m;
  m.dv = (a.v - ref.v).norm() / ref.v.norm();
  const double c = std::clamp(a.v.normalized().dot(ref.v.normalized()), -1.0, 1.0);
  m.angle_deg = std::acos(c) * kDeg;
  m.dt_exit = std::abs(a.t - ref.t) / ref.t;
  return m;
}

// Runs a case down the ladder and checks that every rung has the reference's fate. Returns the
// paper's step's mismatch and the next-to-finest rung's, for the caller's bounds.
struct LadderResult {
  Mismatch paper, converged;
  double overlap = 0, large_moved = 0;
};

LadderResult run_ladder(const GapRun& c) {
  const std::vector<double> dts = ladder();
  std::vector<Exit> exits;
  for (double dt : dts) exits.push_back(pass_gap(c, dt));
  const Exit& ref = exits.back();
  LadderResult out;
  std::printf("H7 %s:\n", c.name.c_str());
  for (std::size_t k = 0; k < dts.size(); ++k) {
    const Exit& e = exits[k];
    out.overlap = std::max(out.overlap, e.max_overlap);
    out.large_moved = std::max(out.large_moved, e.large_moved);
    EXPECT_EQ(static_cast<int>(e.fate), static_cast<int>(ref.fate))
        << c.name << ": " << fate_name(e.fate) << " at dt = " << dts[k] << " s, "
        << fate_name(ref.fate) << " at the reference";
    if (e.fate != Fate::Passed || ref.fate != Fate::Passed) {
      std::printf("  dt %.3e s: %s\n", dts[k], fate_name(e.fate));
      continue;
    }
    const Mismatch m = mismatch(e, ref);
    if (k == 0) out.paper = m;
    if (k + 2 == dts.size()) out.converged = m;
    std::printf("  dt %.3e s: %s, exit v (%+.5f, %+.5f, %+.5f) m/s at %.4f ms, peak overlap %.2f "
                "um; vs reference: |dv|/v %.2e, direction %.3f deg, time %.2e\n",
                dts[k], fate_name(e.fate), e.v.x(), e.v.y(), e.v.z(), e.t * 1e3,
                e.max_overlap * 1e6, m.dv, m.angle_deg, m.dt_exit);
  }
  EXPECT_EQ(static_cast<int>(ref.fate), static_cast<int>(Fate::Passed))
      << c.name << ": the case is meant to pass at dt -> 0";
  return out;
}

void expect_ladder_bounds(const char* what, const std::vector<GapRun>& cases, const Mismatch& bound,
                          const Mismatch& converged_bound) {
  Mismatch paper, converged;
  double overlap = 0, moved = 0;
  for (const GapRun& c : cases) {
    const LadderResult l = run_ladder(c);
    paper.worst_of(l.paper);
    converged.worst_of(l.converged);
    overlap = std::max(overlap, l.overlap);
    moved = std::max(moved, l.large_moved);
    EXPECT_LT(l.paper.dv, bound.dv) << c.name;
    EXPECT_LT(l.paper.angle_deg, bound.angle_deg) << c.name;
    EXPECT_LT(l.paper.dt_exit, bound.dt_exit) << c.name;
    EXPECT_LT(l.converged.dv, converged_bound.dv) << c.name;
    EXPECT_LT(l.converged.angle_deg, converged_bound.angle_deg) << c.name;
    EXPECT_LT(l.converged.dt_exit, converged_bound.dt_exit) << c.name;
  }
  std::printf("H7 %s, worst at dt = %.2e s vs the reference (dt = %.2e s): exit velocity "
              "%.2e (bound %.2g), direction %.3f deg (bound %.2g), exit time %.2e (bound %.2g); "
              "at dt = %.2e s: %.2e, %.4f deg, %.2e; largest overlap %.2f um, heavy spheres moved "
              "%.1e m (bound 1e-11)\n",
              what, kPaperDt, ladder().back(), paper.dv, bound.dv, paper.angle_deg, bound.angle_deg,
              paper.dt_exit, bound.dt_exit, ladder()[3], converged.dv, converged.angle_deg,
              converged.dt_exit, overlap * 1e6, moved);
  EXPECT_LT(moved, 1e-11) << "the large spheres must stand still"; // measured 2.9e-12 m
}

GapRun ballistic_oblique(double gap, double psi_deg, double speed) {
  const double psi = psi_deg / kDeg;
  const Vec3 dir(std::sin(psi), 0, -std::cos(psi));
  const double lead = phys::radius(1) + phys::radius(0) + 0.2e-3;
  GapRun c;
  char name[160];
  std::snprintf(name, sizeof name, "ballistic, gap d %+.0f um, path %.0f deg from plumb, %.1f m/s",
                (gap - phys::kDS) * 1e6, psi_deg, speed);
  c.name = name;
  c.drive = Drive::Ballistic;
  c.gap = gap;
  c.start = -lead * dir; // the straight path crosses the middle of the gap
  c.velocity = speed * dir;
  return c;
}

// Straight down, a tenth of a micron off the middle (a perfectly centred sphere cannot spin).
GapRun ballistic_plumb(double gap, double speed) {
  GapRun c = ballistic_oblique(gap, 0.0, speed);
  c.start.x() += 0.1e-6;
  return c;
}

GapRun shoulder(double gap, double angle_deg) {
  GapRun c;
  char name[160];
  std::snprintf(name, sizeof name, "gravity, gap d %+.0f um, rolls off the shoulder from %.0f deg",
                (gap - phys::kDS) * 1e6, angle_deg);
  c.name = name;
  c.drive = Drive::Gravity;
  c.gap = gap;
  c.shoulder = true;
  c.angle = angle_deg / kDeg;
  return c;
}

// Dropped from rest `height` above the point where it first touches, 0.1 um off the middle.
GapRun drop(double gap, double height) {
  const double reach = phys::radius(1) + phys::radius(0);
  const double x = phys::radius(1) + 0.5 * gap;
  GapRun c;
  char name[160];
  std::snprintf(name, sizeof name, "gravity, gap d %+.0f um, dropped from %.2f mm above the touch",
                (gap - phys::kDS) * 1e6, height * 1e3);
  c.name = name;
  c.drive = Drive::Gravity;
  c.gap = gap;
  c.start = Vec3(0.1e-6, 0, std::sqrt(std::max(0.0, reach * reach - x * x)) + height + 1e-7);
  return c;
}

// The threshold of a narrow-gap case in the parameter `make` takes (a speed or a drop height):
// trapped below, passing above; by bisection to a relative width of 1e-6 in [lo, hi] at step dt.
template <class Make>
double threshold(Make make, double lo, double hi, double dt) {
  EXPECT_EQ(static_cast<int>(pass_gap(make(lo), dt).fate), static_cast<int>(Fate::Trapped))
      << "the bracket's low end must trap, dt = " << dt;
  EXPECT_EQ(static_cast<int>(pass_gap(make(hi), dt).fate), static_cast<int>(Fate::Passed))
      << "the bracket's high end must pass, dt = " << dt;
  while (hi - lo > 1e-6 * hi) {
    const double mid = 0.5 * (lo + hi);
    (pass_gap(make(mid), dt).fate == Fate::Passed ? hi : lo) = mid;
  }
  return hi;
}

// ---------------------------------------------------------------------------------------------
// H8: the hopper of decks/hopper-demo.toml.

constexpr double kConeR0 = 0.006, kConeR1 = 0.045, kConeH = 0.06;

WallSpec hopper_cone() {
  ConeWall c;
  c.bottom_radius = kConeR0;
  c.top_radius = kConeR1;
  c.height = kConeH;
  return {"cone", c};
}

WallSpec hopper_plate() {
  PlaneWall p;
  p.outer_radius = 0.012;
  return {"outlet-plate", p};
}

// The cone's meridian at azimuth 0 (the x-z half-plane, x > 0): up the face, and the face's
// inward normal.
Vec3 cone_up() {
  return Vec3(kConeR1 - kConeR0, 0, kConeH).normalized();
}
Vec3 cone_inward() {
  return Vec3(-kConeH, 0, kConeR1 - kConeR0).normalized();
}

// Position of the foot of x on the cone's meridian line, in units of the face's length: < 0 is
// below the outlet rim.
double cone_foot(const Vec3& x) {
  const double sx = kConeR1 - kConeR0, sz = kConeH;
  return ((std::hypot(x.x(), x.y()) - kConeR0) * sx + x.z() * sz) / (sx * sx + sz * sz);
}

Scene hopper_scene(double dt, const Vec3& gravity, std::vector<WallSpec> walls) {
  Scene s = phys::box_scene(dt, Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02), 0.01);
  s.gravity = gravity;
  s.walls = std::move(walls);
  s.time.duration = 1.0;
  return s;
}

struct RimCrossing {
  double jump = 0;   // largest |F(k) - F(k-1)| / m g
  double jump_t = 0; // when
  double t_rim = -1; // the foot passes the rim: the contact becomes the rim's
  double t_off = -1; // the sphere leaves the rim
  double v_rim = 0;  // speed when it reaches the rim
  double f_face = 0; // wall force / m g while rolling on the face, just before the rim
};

// Steps the one-sphere scene `s` (species sp, under gravity g) and samples the wall force (the
// net force less the weight: the sphere touches nothing else) every step, from 3 ms on (past the
// start's settling) until 1 ms after the sphere has left the wall. `at_edge(x)` says when the
// sphere's foot has reached the edge, where its contact becomes the rim's.
template <class AtEdge>
RimCrossing follow_crossing(const Scene& s, int sp, const Vec3& g, double dt, AtEdge at_edge) {
  const double m = phys::mass(sp);
  Simulation sim(s, Comm());
  RimCrossing o;
  Vec3 f_prev = Vec3::Zero();
  bool touching_before = true;
  const auto max_steps = static_cast<std::int64_t>(0.1 / dt);
  for (std::int64_t k = 0; k < max_steps; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    const Vec3 f_wall = p.f[0] - m * g;
    if (o.t_rim < 0 && at_edge(p.x[0])) {
      o.t_rim = sim.time();
      o.v_rim = p.v[0].norm();
      o.f_face = f_prev.norm() / (m * phys::kG0);
    }
    if (o.t_off < 0 && touching_before && p.contacts[0] == 0) o.t_off = sim.time();
    if (k > 0 && sim.time() > 3e-3) {
      const double j = (f_wall - f_prev).norm() / (m * phys::kG0);
      if (j > o.jump) {
        o.jump = j;
        o.jump_t = sim.time();
      }
    }
    touching_before = p.contacts[0] > 0;
    f_prev = f_wall;
    if (o.t_off > 0 && sim.time() > o.t_off + 1e-3) break;
  }
  return o;
}

// Species sp starts at rest 0.3 mm (foot to rim) up the cone face, at its static overlap, and
// rolls down over the open outlet's rim.
RimCrossing cross_rim(int sp, double dt) {
  const double r = phys::radius(sp), m = phys::mass(sp);
  const Vec3 g(0, 0, -phys::kG0);
  Scene s = hopper_scene(dt, g, {hopper_cone()});
  const double overlap = phys::static_overlap(sp, m * phys::kG0 * cone_inward().z());
  s.particles = {scenes::particle(sp, Vec3(kConeR0, 0, 0) + 0.3e-3 * cone_up() +
                                          (r - overlap) * cone_inward())};
  return follow_crossing(s, sp, g, dt, [](const Vec3& x) { return cone_foot(x) <= 0; });
}

// Species sp on a horizontal annulus (hole of radius 5 mm around the origin), gravity tilted
// 10 degrees toward the hole, starting at rest 0.3 mm (foot to edge) out from the edge at its
// static overlap; the edge is reached when the foot (the centre's projection) passes it.
RimCrossing cross_annulus_edge(int sp, double dt) {
  constexpr double kHole = 5e-3;
  const double r = phys::radius(sp), m = phys::mass(sp);
  const double tilt = 10 / kDeg;
  const Vec3 g = phys::kG0 * Vec3(-std::sin(tilt), 0, -std::cos(tilt));
  PlaneWall ring;
  ring.normal = Vec3::UnitZ();
  ring.inner_radius = kHole;
  Scene s = hopper_scene(dt, g, {{"ring", ring}});
  const double overlap = phys::static_overlap(sp, m * phys::kG0 * std::cos(tilt));
  s.particles = {scenes::particle(sp, Vec3(kHole + 0.3e-3, 0, r - overlap))};
  return follow_crossing(s, sp, g, dt,
                         [](const Vec3& x) { return std::hypot(x.x(), x.y()) <= kHole; });
}

// H8a/H8c's check for both species: at the paper's step the largest step change of the wall
// force stays below bound[species], and it shrinks by more than 3.5x with a 4x smaller step
// (from dt = 1e-5 s to 2.5e-6 s), which a jump would not.
void expect_continuous_crossing(const char* tag, RimCrossing (*cross)(int, double),
                                const double (&bound)[2]) {
  constexpr double kShrink = 3.5;
  for (int sp : {0, 1}) {
    double jump[3] = {0, 0, 0};
    const double dts[3] = {kPaperDt, kDeckDt, kDeckDt / 4};
    for (int k = 0; k < 3; ++k) {
      const RimCrossing c = cross(sp, dts[k]);
      jump[k] = c.jump;
      std::printf("%s species %d, dt = %.2e s: edge reached at %.3f ms at %.3f m/s (face force "
                  "%.3f m g), left at %.3f ms; largest step change of the wall force %.3e m g at "
                  "%.3f ms\n",
                  tag, sp, dts[k], c.t_rim * 1e3, c.v_rim, c.f_face, c.t_off * 1e3, c.jump,
                  c.jump_t * 1e3);
      EXPECT_GT(c.t_rim, 0) << tag << ": the sphere must reach the edge";
      EXPECT_GT(c.t_off, c.t_rim) << tag << ": and roll over it before it leaves";
    }
    const double shrink = jump[1] / jump[2];
    std::printf("%s species %d: largest step change %.3e m g at the paper's step (bound %.0e); "
                "4x smaller step: %.2fx smaller change (bound > %.1f)\n",
                tag, sp, jump[0], bound[sp], shrink, kShrink);
    EXPECT_LT(jump[0], bound[sp]) << tag << " species " << sp;
    EXPECT_GT(shrink, kShrink) << tag << " species " << sp << ": a jump does not shrink with dt";
  }
}

struct CornerRest {
  double speed = 0, spin = 0, force_ratio = 0, creep = 0;
  int contacts_min = 99, contacts_max = 0;
  double settled_at = -1; // first time at under 1e-5 m/s touching both walls
};

// Species sp in the cone-plate corner at azimuth 0 (gravity tilted 10 degrees toward +x): placed
// a hair (0.1 um) off both walls, or 2 mm up the face. Watched after 0.5 s for 0.1 s.
CornerRest rest_in_corner(int sp, double dt, bool rolled_in) {
  const double r = phys::radius(sp);
  const double tilt = 10 / kDeg;
  Scene s = hopper_scene(dt, phys::kG0 * Vec3(std::sin(tilt), 0, -std::cos(tilt)),
                         {hopper_cone(), hopper_plate()});
  // Touching the plate (z = r) and at distance r from the face.
  const Vec3 in = cone_inward();
  const Vec3 corner(kConeR0 + (in.z() * r - r) / (-in.x()), 0, r);
  const Vec3 x0 =
      rolled_in ? Vec3(corner + 2e-3 * cone_up() + 1e-7 * in) : Vec3(corner + Vec3(-1e-7, 0, 1e-7));
  s.particles = {scenes::particle(sp, x0)};
  Simulation sim(s, Comm());
  CornerRest o;
  const auto settle = static_cast<std::int64_t>(std::llround(0.5 / dt));
  const auto watch = static_cast<std::int64_t>(std::llround(0.1 / dt));
  for (std::int64_t k = 0; k < settle; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    if (o.settled_at < 0 && p.contacts[0] == 2 && p.v[0].norm() < 1e-5) o.settled_at = sim.time();
  }
  const Vec3 x_watch = sim.particles().x[0];
  for (std::int64_t k = 0; k < watch; ++k) {
    sim.step();
    const Particles& p = sim.particles();
    o.speed = std::max(o.speed, p.v[0].norm());
    o.spin = std::max(o.spin, p.omega[0].norm());
    o.force_ratio = std::max(o.force_ratio, p.f[0].norm() / (p.mass[0] * phys::kG0));
    o.contacts_min = std::min(o.contacts_min, p.contacts[0]);
    o.contacts_max = std::max(o.contacts_max, p.contacts[0]);
  }
  o.creep = (sim.particles().x[0] - x_watch).norm();
  return o;
}

} // namespace

TEST(StabilityH7, BallisticPassageThroughTheGapMatchesVanishingDt) {
  const double d = phys::kDS;
  const std::vector<GapRun> cases = {
      ballistic_oblique(d + 40e-6, 7.0, 0.3), ballistic_oblique(d + 40e-6, 7.0, 1.0),
      ballistic_plumb(d - 2e-6, 0.3), ballistic_plumb(d - 2e-6, 1.0)};
  // Measured: 1.25e-2, 0.405 deg, 6.8e-3 at the paper's step (the 7-degree graze at 0.3 and
  // 1 m/s; the squeeze through the narrow gap agrees to 1e-4); 2.4e-4, 0.003 deg, 1.4e-4 at
  // dt = 3.5e-7 s.
  expect_ladder_bounds("ballistic", cases, Mismatch{1.6e-2, 0.5, 9e-3},
                       Mismatch{3.5e-4, 5e-3, 2e-4});
}

TEST(StabilityH7, FallUnderGravityThroughTheGapMatchesVanishingDt) {
  const double d = phys::kDS;
  const std::vector<GapRun> cases = {shoulder(d + 40e-6, 10), shoulder(d + 40e-6, 30),
                                     drop(d - 2e-6, 1e-3), drop(d - 2e-6, 2e-3)};
  // Measured: 4.95e-2, 2.66 deg, 2.8e-2 at the paper's step (the roll-off from 10 degrees: the
  // rolling on the shoulder agrees to 1e-4 deg after 50 ms, the difference comes from the
  // sphere's impact on the other large sphere, resolved by 5-8 steps); 6.1e-4, 0.035 deg,
  // 3.7e-4 at dt = 3.5e-7 s.
  expect_ladder_bounds("under gravity", cases, Mismatch{6e-2, 3.5, 3.5e-2},
                       Mismatch{8e-4, 0.05, 5e-4});
}

TEST(StabilityH7, NarrowGapTrapsBelowTheSameThresholdAsAtVanishingDt) {
  const double d = phys::kDS;
  const double fine = ladder().back();
  struct Threshold {
    const char* what;
    double paper, reference;
  };
  std::vector<Threshold> found;
  for (double eta : {1e-6, 4e-6}) {
    const auto make = [&](double v) { return ballistic_plumb(d - 2 * eta, v); };
    const double lo = eta < 2e-6 ? 0.05 : 0.2, hi = eta < 2e-6 ? 0.3 : 0.8;
    found.push_back(
        {eta < 2e-6 ? "ballistic speed, gap d - 2 um (m/s)" : "ballistic speed, gap d - 8 um (m/s)",
         threshold(make, lo, hi, kPaperDt), threshold(make, lo, hi, fine)});
  }
  {
    const auto make = [&](double h) { return drop(d - 2e-6, h); };
    found.push_back({"drop height, gap d - 2 um (mm)", 1e3 * threshold(make, 0.0, 1.5e-3, kPaperDt),
                     1e3 * threshold(make, 0.0, 1.5e-3, fine)});
  }
  for (const Threshold& t : found) {
    const double rel = t.paper / t.reference - 1;
    std::printf("H7 threshold, %s: %.7f at dt = %.2e s, %.7f at dt = %.2e s (%+.2e; bounds "
                "+1e-5 above, 1e-4 either way)\n",
                t.what, t.paper, kPaperDt, t.reference, fine, rel);
    // Whatever passes at dt -> 0 passes at the paper's step, but for a sliver just above the
    // threshold: the paper's step's threshold may lie above the reference's by at most 1e-5
    // (measured 4.8e-6, the 8 um gap), and within 1e-4 either way (measured 5.2e-5, the drop).
    EXPECT_LT(rel, 1e-5) << t.what;
    EXPECT_LT(std::abs(rel), 1e-4) << t.what;
  }
  // The rule itself: just above the reference's threshold (+1e-5), the paper's step passes.
  EXPECT_EQ(
      static_cast<int>(
          pass_gap(ballistic_plumb(d - 2e-6, found[0].reference * (1 + 1e-5)), kPaperDt).fate),
      static_cast<int>(Fate::Passed));
  EXPECT_EQ(
      static_cast<int>(
          pass_gap(ballistic_plumb(d - 8e-6, found[1].reference * (1 + 1e-5)), kPaperDt).fate),
      static_cast<int>(Fate::Passed));
  EXPECT_EQ(static_cast<int>(
                pass_gap(drop(d - 2e-6, 1e-3 * found[2].reference * (1 + 1e-5)), kPaperDt).fate),
            static_cast<int>(Fate::Passed));
}

TEST(StabilityH8, WallForceIsContinuousOverTheOutletRim) {
  // Measured at the paper's step: 4.10e-2 m g (small) and 7.98e-3 m g (large), 90 us after the
  // foot passes the rim, while the sphere tips over it; the change shrinks 4.03x and 4.01x from
  // dt = 1e-5 s to 2.5e-6 s. A lost rim contact drops the face force, 0.6 m g, in one step.
  expect_continuous_crossing("H8a", cross_rim, {5e-2, 1e-2});
}

TEST(StabilityH8, WallForceIsContinuousOverTheEdgeOfAnAnnulus) {
  // Measured at the paper's step: 7.10e-3 m g (small) and 2.57e-3 m g (large); the change shrinks
  // 4.03x and 4.00x from dt = 1e-5 s to 2.5e-6 s. Without the edge contact: ~1 m g, no shrink.
  expect_continuous_crossing("H8c", cross_annulus_edge, {1e-2, 4e-3});
}

TEST(StabilityH8, SphereInTheConePlateCornerComesToRestAndStays) {
  CornerRest worst;
  double settled = 0;
  for (int sp : {0, 1})
    for (double dt : {kPaperDt, kDeckDt})
      for (bool rolled : {false, true}) {
        const CornerRest c = rest_in_corner(sp, dt, rolled);
        std::printf("H8b species %d, dt = %.2e s, %s: at rest in the corner from %.1f ms; over "
                    "the 100 ms watched: speed %.2e m/s, spin %.2e rad/s, net force / weight "
                    "%.2e, creep %.2e m, contacts %d-%d\n",
                    sp, dt, rolled ? "rolled in from 2 mm up the face" : "placed",
                    c.settled_at * 1e3, c.speed, c.spin, c.force_ratio, c.creep, c.contacts_min,
                    c.contacts_max);
        EXPECT_EQ(c.contacts_min, 2) << "species " << sp << ": it must rest on both walls";
        EXPECT_EQ(c.contacts_max, 2) << "species " << sp;
        EXPECT_GT(c.settled_at, 0);
        settled = std::max(settled, c.settled_at);
        worst.speed = std::max(worst.speed, c.speed);
        worst.spin = std::max(worst.spin, c.spin);
        worst.force_ratio = std::max(worst.force_ratio, c.force_ratio);
        worst.creep = std::max(worst.creep, c.creep);
      }
  // Measured (round-off: the resting state is exact to a few ulps): 4.75e-14 m/s, 1.99e-11 rad/s,
  // 9.0e-13 of the weight, 1.9e-17 m. The speed is the full-step velocity, which a force
  // flipping sign every step does not show (the half-step velocities carry it); the net force
  // and the creep do.
  std::printf("H8b worst: at rest by %.1f ms; then speed %.2e m/s (bound 1e-13), spin %.2e rad/s "
              "(bound 3e-11), net force / weight %.2e (bound 2e-12), creep %.2e m over 100 ms "
              "(bound 5e-17)\n",
              settled * 1e3, worst.speed, worst.spin, worst.force_ratio, worst.creep);
  EXPECT_LT(worst.speed, 1e-13);
  EXPECT_LT(worst.spin, 3e-11);
  EXPECT_LT(worst.force_ratio, 2e-12);
  EXPECT_LT(worst.creep, 5e-17);
}
