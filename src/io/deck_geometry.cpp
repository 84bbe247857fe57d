#include "deck_geometry.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>
#include <vector>

namespace segdem::deck {

namespace {

// Placement attempts. A feed event gives up on the first particle that cannot be placed (the
// rest is owed to the next event), so beyond a few thousand attempts a full region only costs
// time: 1e9 attempts against a blocked inlet kept one event busy for minutes, deaf to SIGTERM.
// 10,000 attempts find a place with 99.99 % certainty wherever one in 1,000 random points is
// free, and bound an event against a full region to well under a second. The one-shot pack
// gets more (it also gives up at the first failure, once).
constexpr std::int64_t kMaxFeedAttempts = 10'000;
constexpr std::int64_t kMaxPackAttempts = 1'000'000;

constexpr char kAxisNames[] = "xyz";

// Repeated normalisation in floating point need not settle: v/|v| divided by its own norm can
// move by an ulp, and can even cycle. The unit vector used is the lexicographically smallest of
// the cycle (or the fixed point) that it ends in. Normalising that vector again ends in the same
// cycle, so a unit vector written to the resolved deck reads back bit for bit.
Vec3 canonical_unit(const Vec3& v) {
  const auto less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
  };
  std::vector<Vec3> path{v / v.norm()};
  for (int i = 0; i < 64; ++i) {
    const Vec3 next = path.back() / path.back().norm();
    const auto seen = std::find(path.begin(), path.end(), next);
    if (seen != path.end()) return *std::min_element(seen, path.end(), less);
    path.push_back(next);
  }
  return path.back();
}

// The direction of the vector given for `key`; zero vectors are rejected.
Vec3 unit(const Table& t, std::string_view key, Vec3 v) {
  if (v.cwiseAbs().maxCoeff() == 0)
    t.fail_value(key, "expected a non-zero vector (a direction; its length does not matter)");
  if (!std::isnormal(v.squaredNorm())) v /= v.cwiseAbs().maxCoeff(); // avoid under/overflow
  return canonical_unit(v);
}

// Fails unless the box [lo, hi] lies inside the domain; the message is attached to lo_key or
// hi_key, whichever side leaves it.
void check_box_in_domain(const Table& t, std::string_view lo_key, std::string_view hi_key,
                         const std::string& what, const Vec3& lo, const Vec3& hi, const Scene& s,
                         const std::string& detail = {}) {
  for (int i = 0; i < 3; ++i) {
    if (lo[i] >= s.domain_lo[i] && hi[i] <= s.domain_hi[i]) continue;
    const std::string axis(1, kAxisNames[i]);
    t.fail_value(lo[i] < s.domain_lo[i] ? lo_key : hi_key,
                 what + detail + " spans " + axis + " = " + approx(lo[i]) + " .. " + approx(hi[i]) +
                     " m, outside the domain (" + axis + " = " + approx(s.domain_lo[i]) + " .. " +
                     approx(s.domain_hi[i]) + " m): expected " + what + " inside [domain]");
  }
}

// ------------------------------------------------------------------------------------ walls

std::string_view owner_of(WallType type) {
  switch (type) {
  case WallType::Plane:
    return "a plane wall";
  case WallType::Cone:
    return "a cone wall";
  case WallType::Cylinder:
    return "a cylinder wall";
  }
  return "a wall";
}

PlaneWall read_plane(const Table& t) {
  PlaneWall p;
  p.point = t.vec3("point", "a point on the plane, m");
  p.normal = unit(t, "normal", t.vec3("normal", "normal pointing to the particle side"));
  p.inner_radius =
      t.real("inner_radius", non_negative("inner radius of the annulus around point, m"), 0.0);
  const Bounds outer{p.inner_radius,
                     true,
                     kInf,
                     false,
                     "outer radius of the annulus around point in m; inf: unbounded",
                     true};
  p.outer_radius = t.real("outer_radius", outer, kInf);
  return p;
}

ConeWall read_cone(const Table& t) {
  ConeWall c;
  c.bottom_center = t.vec3("bottom_center", "centre of the narrow bottom end, m");
  c.axis = unit(t, "axis", t.vec3("axis", "axis, pointing up from the bottom", Vec3::UnitZ()));
  c.bottom_radius = t.real("bottom_radius", non_negative("radius of the bottom (outlet) in m"));
  const std::string meaning = "radius of the top in m; a hopper is wider at the top than its "
                              "bottom_radius = " +
                              shortest(c.bottom_radius);
  c.top_radius = t.real("top_radius", {c.bottom_radius, true, kInf, false, meaning});
  c.height = t.real("height", positive("height along the axis, m"));
  return c;
}

CylinderWall read_cylinder(const Table& t) {
  CylinderWall c;
  c.bottom_center = t.vec3("bottom_center", "centre of the bottom end, m");
  c.axis = unit(t, "axis", t.vec3("axis", "axis, pointing up from the bottom", Vec3::UnitZ()));
  c.radius = t.real("radius", positive("radius in m"));
  c.height = t.real("height", positive("height along the axis, m"));
  return c;
}

WallShape read_shape(const Table& t, WallType type) {
  switch (type) {
  case WallType::Plane:
    return read_plane(t);
  case WallType::Cone:
    return read_cone(t);
  case WallType::Cylinder:
    return read_cylinder(t);
  }
  return PlaneWall{};
}

// ------------------------------------------------------------------------------------- feed

// An axisymmetric wall seen from the feed: the feed centre must be above its bottom and closer
// to its axis than its radius at that height (its top radius when above the top).
void check_column(const Table& t, const std::string& label, const Vec3& base, const Vec3& axis,
                  double height, const std::function<double(double)>& radius_at, const Vec3& x) {
  const Vec3 rel = x - base;
  const double h = rel.dot(axis);
  const double r = (rel - h * axis).norm();
  if (h < 0)
    t.fail_value("center", "the feed centre is " + approx(-h) + " m below the bottom of " + label +
                               ": expected the feed above the bottom of every cone and cylinder "
                               "wall");
  const double allowed = radius_at(std::min(h, height));
  if (r >= allowed)
    t.fail_value("center",
                 "the feed centre is " + approx(r) + " m from the axis of " + label +
                     (h > height ? ", above its top of radius " : ", where its radius is ") +
                     approx(allowed) +
                     " m: expected the feed centre over the opening of every cone and "
                     "cylinder wall (closer to the axis than the wall's radius at that "
                     "height, or than its top radius above the top)");
}

void check_encloses(const Table& t, const std::string& name, const ConeWall& c, const Vec3& x) {
  const auto radius = [&c](double h) {
    return c.bottom_radius + (c.top_radius - c.bottom_radius) * h / c.height;
  };
  check_column(t, "cone wall '" + name + "'", c.bottom_center, c.axis, c.height, radius, x);
}

void check_encloses(const Table& t, const std::string& name, const CylinderWall& c, const Vec3& x) {
  const auto radius = [&c](double) { return c.radius; };
  check_column(t, "cylinder wall '" + name + "'", c.bottom_center, c.axis, c.height, radius, x);
}

// A plane wall must not stand between the feed and the particle side: the feed centre has to be
// on the side the normal points to, when it faces the plane's annulus.
void check_encloses(const Table& t, const std::string& name, const PlaneWall& p, const Vec3& x) {
  const Vec3 rel = x - p.point;
  const double dist = rel.dot(p.normal);
  const double rho = (rel - dist * p.normal).norm();
  if (rho < p.inner_radius || rho > p.outer_radius || dist > 0) return;
  t.fail_value("center", "the feed centre is " + approx(-dist) + " m behind plane wall '" + name +
                             "': expected the feed on the particle side of every plane wall "
                             "(the side its normal points to)");
}

void check_feed_enclosed(const Table& t, const Scene& s) {
  for (const WallSpec& w : s.walls)
    std::visit([&](const auto& shape) { check_encloses(t, w.name, shape, s.feed.center); },
               w.shape);
}

void check_feed_in_domain(const Table& t, const Scene& s) {
  const FeedSpec& f = s.feed;
  const Vec3 half = f.shape == InletShape::Circle ? Vec3(f.diameter / 2, f.diameter / 2, 0)
                                                  : Vec3(f.length / 2, f.width / 2, 0);
  const Vec3 lo = f.center - half;
  Vec3 hi = f.center + half;
  hi.z() = f.center.z() + f.region_height;
  check_box_in_domain(t, "center", "center", "the feed insertion region", lo, hi, s);
}

void read_feed_region(const Table& t, FeedSpec& f) {
  f.center = t.vec3("center", "centre of the bottom face of the insertion region, m");
  if (f.shape == InletShape::Circle) {
    f.diameter = t.real("diameter", positive("diameter of the circular inlet, m"));
  } else {
    f.length = t.real("length", positive("slot extent along x, m"));
    f.width = t.real("width", positive("slot extent along y, m"));
  }
  f.region_height = t.real("region_height", positive("height of the insertion region, m"));
}

void read_feed_targets(const Table& t, FeedSpec& f) {
  f.target_count = t.integer("target_count",
                             {0, IntBounds{}.hi, "stop after this many particles; 0: no limit"}, 0);
  f.target_mass =
      t.real("target_mass", non_negative("stop after this mass in kg; 0: no limit"), 0.0);
  if (f.target_count > 0 || f.target_mass > 0) return;
  const std::string given = t.has("target_count")  ? t.quoted("target_count")
                            : t.has("target_mass") ? t.quoted("target_mass")
                                                   : t.where() + ": [feed]";
  fail(given + ": expected feed.target_count > 0 or feed.target_mass > 0 (when the feed "
               "stops), got neither");
}

// Two explicit particles that overlap start with a huge contact force, and two at the same
// position have no contact normal at all (NaN from the first step): refuse both, unless the
// later one opts in with allow_overlap = true.
void check_no_overlap(const Table& t, const Scene& s, const ParticleSpec& p,
                      const std::vector<Table>& earlier) {
  const double r = 0.5 * s.species[static_cast<std::size_t>(p.species)].diameter;
  for (std::size_t j = 0; j < earlier.size(); ++j) {
    const ParticleSpec& q = s.particles[j];
    const double rq = 0.5 * s.species[static_cast<std::size_t>(q.species)].diameter;
    const double d = (p.position - q.position).norm();
    if (d >= (r + rq) * (1 - 1e-12)) continue;
    const std::string what = d == 0 ? "at the same position as particle[" + std::to_string(j) + "]"
                                    : "overlaps particle[" + std::to_string(j) + "] (" +
                                          earlier[j].quoted("position") + "): centre distance " +
                                          approx(d) + " m < sum of radii " + approx(r + rq) + " m";
    t.fail_value("position", what + ": expected explicit particles not to overlap (set "
                                    "allow_overlap = true in this [[particle]] to accept it)");
  }
}

// An explicit particle must not overlap a particle of the [init] state.
void check_clear_of_init(const Table& t, const ParticleSpec& p, double r, const Scene& s) {
  for (const InitParticle& q : s.init.particles) {
    const double rq = 0.5 * s.species[static_cast<std::size_t>(q.species)].diameter;
    const double gap = (p.position - q.position).norm() - r - rq;
    if (gap < 0)
      t.fail_value("position", "the particle overlaps particle id " + std::to_string(q.id) +
                                   " of the [init] state " + s.init.path + " (at " +
                                   vec_text(q.position) + ", overlap " + approx(-gap) +
                                   " m): expected explicit particles clear of the initial "
                                   "state");
  }
}

} // namespace

void read_walls(const Table& root, Scene& s) {
  const std::vector<Table> tables = root.tables("wall");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    Table t = tables[i];
    const WallType type = t.choice("type", kWallTypes);
    t.expect_keys(wall_keys(type), owner_of(type));
    WallSpec w;
    w.name = t.text("name", "wall name", "wall" + std::to_string(i));
    if (w.name.empty()) t.fail_value("name", "expected a non-empty name");
    for (std::size_t j = 0; j < i; ++j)
      if (s.walls[j].name == w.name)
        t.fail_value("name", "duplicate wall name (wall[" + std::to_string(j) +
                                 "] has it): expected unique names");
    w.shape = read_shape(t, type);
    s.walls.push_back(w);
  }
}

void read_feed(const Table& root, Scene& s) {
  if (!root.has("feed")) return; // no [feed]: nothing is inserted
  Table t = *root.subtable("feed");
  FeedSpec& f = s.feed;
  f.enabled = true;
  f.shape = t.choice("shape", kInletShapes);
  t.expect_keys(feed_keys(f.shape),
                f.shape == InletShape::Circle ? "a circle feed" : "a slot feed");
  read_feed_region(t, f);
  f.mass_rate = t.real("mass_rate", positive("feed rate in kg/s"));
  f.velocity = t.vec3("velocity", "initial velocity of inserted particles, m/s", Vec3::Zero());
  f.start_time = t.real("start_time", non_negative("simulated time when feeding starts, s"), 0.0);
  f.interval = t.real("interval", positive("simulated s between insertion events"), 20 * s.time.dt);
  read_feed_targets(t, f);
  f.max_attempts = static_cast<int>(t.integer(
      "max_attempts", {1, kMaxFeedAttempts, "placement attempts per particle per event"}, 50));
  check_feed_in_domain(t, s);
  check_feed_enclosed(t, s);
}

void read_pack(const Table& root, Scene& s) {
  if (!root.has("pack")) return; // no [pack]: no initial bed
  const Table t = section(root, "pack", kPackKeys);
  PackSpec& p = s.pack;
  p.enabled = true;
  p.count = t.integer("count", {1, IntBounds{}.hi, "number of particles to place"});
  p.lo = t.vec3("lo", "lowest corner of the packing box, m");
  p.hi = t.vec3("hi", "highest corner of the packing box, m");
  if (!(p.lo.array() < p.hi.array()).all())
    t.fail_value("hi", "expected hi > lo in every component (pack.lo = " + vec_text(p.lo) + ")");
  check_box_in_domain(t, "lo", "hi", "the pack box", p.lo, p.hi, s);
  p.max_attempts = static_cast<int>(
      t.integer("max_attempts", {1, kMaxPackAttempts, "placement attempts per particle"}, 200));
  p.velocity = t.vec3("velocity", "initial velocity of packed particles, m/s", Vec3::Zero());
}

void read_particles(const Table& root, Scene& s) {
  std::vector<std::string_view> names;
  for (const SpeciesSpec& sp : s.species) names.push_back(sp.name);
  std::vector<Table> tables; // of the particles read so far
  for (Table t : root.tables("particle")) {
    t.expect_keys(kParticleKeys);
    ParticleSpec p;
    const std::string name = t.text("species", "name of a [[species]]");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      t.fail_value("species", "unknown species: expected one of " + quoted_names(names) +
                                  did_you_mean(name, names, {}, '"'));
    p.species = static_cast<int>(it - names.begin());
    p.position = t.vec3("position", "centre of the particle, m");
    p.velocity = t.vec3("velocity", "velocity, m/s", Vec3::Zero());
    p.omega = t.vec3("omega", "angular velocity, rad/s", Vec3::Zero());
    const double r = 0.5 * s.species[static_cast<std::size_t>(p.species)].diameter;
    const Vec3 reach(r, r, r);
    check_box_in_domain(t, "position", "position", "the particle", p.position - reach,
                        p.position + reach, s, " (radius " + approx(r) + " m)");
    p.allow_overlap = t.boolean("allow_overlap", false);
    if (!p.allow_overlap) check_no_overlap(t, s, p, tables);
    check_clear_of_init(t, p, r, s);
    s.particles.push_back(p);
    tables.push_back(t);
  }
}

} // namespace segdem::deck
