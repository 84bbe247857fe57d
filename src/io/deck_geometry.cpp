#include "deck_geometry.hpp"

#include "deck_keys.hpp"
#include "segdem/io/init_state.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>
#include <vector>

namespace segdem::deck {

namespace {

constexpr char kAxisNames[] = "xyz";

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

WallShape read_shape(const Table& t, WallType type) {
  switch (type) {
  case WallType::Plane: {
    PlaneWall p;
    read_keys(t, plane_table_keys(), p);
    return p;
  }
  case WallType::Cone: {
    ConeWall c;
    read_keys(t, cone_table_keys(), c);
    return c;
  }
  case WallType::Cylinder: {
    CylinderWall c;
    read_keys(t, cylinder_table_keys(), c);
    return c;
  }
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
  Vec3 half = f.shape == InletShape::Circle ? Vec3(f.diameter / 2, f.diameter / 2, 0)
                                            : Vec3(f.length / 2, f.width / 2, 0);
  if (f.placement == FeedPlacement::Center) { // a sphere may reach its radius past the edge
    double r_max = 0;
    for (const SpeciesSpec& sp : s.species) r_max = std::max(r_max, sp.diameter / 2);
    half += Vec3(r_max, r_max, 0);
  }
  const Vec3 lo = f.center - half;
  Vec3 hi = f.center + half;
  hi.z() = f.center.z() + f.region_height;
  check_box_in_domain(t, "center", "center", "the feed insertion region", lo, hi, s);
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

// An explicit particle that starts inside a wall is shot out of it (a sphere half a diameter
// into the floor left at 11 m/s), and one behind a wall face is outside the vessel.
// allow_overlap accepts a start in contact, never one wholly behind a wall face.
void check_clear_of_walls(const Table& t, const Scene& s, const ParticleSpec& p, double r) {
  for (const WallSpec& w : s.walls) {
    // As for an [init] state: a resting contact's overlap (well under 5 % of d) is accepted.
    const double depth = wall_penetration(w.shape, p.position, r);
    if (depth >= 2 * r)
      t.fail_value("position", "the particle (radius " + approx(r) +
                                   " m) is wholly behind the "
                                   "face of wall '" +
                                   w.name + "' (" + approx(depth) +
                                   " m in): expected explicit particles inside the vessel "
                                   "(allow_overlap = true accepts a start in contact, not "
                                   "outside)");
    if (!p.allow_overlap && depth > kInitWallTolerance * 2 * r)
      t.fail_value("position",
                   "the particle (radius " + approx(r) + " m) is " + approx(depth) +
                       " m into wall '" + w.name + "'" + " (" + approx(100 * depth / (2 * r)) +
                       " % of its diameter, more than " + approx(100 * kInitWallTolerance) + " %)" +
                       ": expected explicit particles clear of the walls (set "
                       "allow_overlap = true in this [[particle]] to start in "
                       "contact)");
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
    w.name = "wall" + std::to_string(i); // the derived default
    read_keys(t, wall_table_keys(), w);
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
  f.interval = 20 * s.time.dt; // the derived default
  read_keys(t, feed_table_keys(), f, name_of(kInletShapes, f.shape));
  check_feed_in_domain(t, s);
  check_feed_enclosed(t, s);
}

void read_pack(const Table& root, Scene& s) {
  if (!root.has("pack")) return; // no [pack]: no initial bed
  const Table t = section(root, "pack", section_keys("pack"));
  PackSpec& p = s.pack;
  p.enabled = true;
  read_keys(t, pack_table_keys(), p);
  check_box_in_domain(t, "lo", "hi", "the pack box", p.lo, p.hi, s);
}

void read_particles(const Table& root, Scene& s) {
  std::vector<std::string_view> names;
  for (const SpeciesSpec& sp : s.species) names.push_back(sp.name);
  std::vector<Table> tables; // of the particles read so far
  for (Table t : root.tables("particle")) {
    t.expect_keys(section_keys("particle"));
    ParticleSpec p;
    const std::string name = t.text("species", "name of a [[species]]");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      t.fail_value("species", "unknown species: expected one of " + quoted_names(names) +
                                  did_you_mean(name, names, {}, '"'));
    p.species = static_cast<int>(it - names.begin());
    read_keys(t, particle_table_keys(), p);
    const double r = 0.5 * s.species[static_cast<std::size_t>(p.species)].diameter;
    const Vec3 reach(r, r, r);
    check_box_in_domain(t, "position", "position", "the particle", p.position - reach,
                        p.position + reach, s, " (radius " + approx(r) + " m)");
    if (!p.allow_overlap) check_no_overlap(t, s, p, tables);
    check_clear_of_walls(t, s, p, r);
    check_clear_of_init(t, p, r, s);
    s.particles.push_back(p);
    tables.push_back(t);
  }
}

} // namespace segdem::deck
