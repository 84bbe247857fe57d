// Every deck key, declared once: name, accepted values, default, help text (the meaning column
// of docs/deck-reference.md), physics or not, and the Scene member it fills. The section
// readers (deck.cpp, deck_geometry.cpp, deck_init.cpp) call read_keys on these lists and add
// only the checks that relate keys to each other; the resolved deck writes them with
// write_keys; `segdem keys` prints them.
#include "deck_keys.hpp"

#include "segdem/io/json.hpp"

#include <algorithm>
#include <cmath>

namespace segdem::deck {

// ------------------------------------------------------------------------- value texts

std::string toml_number(double x) {
  std::string s = shortest(x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string toml_vector(const Vec3& v) {
  return "[" + toml_number(v.x()) + ", " + toml_number(v.y()) + ", " + toml_number(v.z()) + "]";
}

std::string toml_bool(bool b) {
  return b ? "true" : "false";
}

// TOML's basic-string escapes are JSON's (\", \\, \uXXXX): one escaper for both.
std::string toml_string(std::string_view s) {
  return json_string(s);
}

std::string real_type(const Bounds& b, std::string_view name) {
  const bool has_lo = std::isfinite(b.lo), has_hi = std::isfinite(b.hi);
  const std::string n(name);
  std::string s = "real";
  if (has_lo && has_hi)
    s = shortest(b.lo) + (b.lo_open ? " < " : " ≤ ") + n + (b.hi_open ? " < " : " ≤ ") +
        shortest(b.hi);
  else if (has_lo)
    s = std::string("real ") + (b.lo_open ? "> " : "≥ ") + shortest(b.lo);
  else if (has_hi)
    s = std::string("real ") + (b.hi_open ? "< " : "≤ ") + shortest(b.hi);
  return b.allow_infinite ? s + ", or `inf`" : s;
}

std::string integer_type(const IntBounds& b, std::string_view) {
  const bool has_lo = b.lo != std::numeric_limits<std::int64_t>::min();
  const bool has_hi = b.hi != std::numeric_limits<std::int64_t>::max();
  if (has_lo && has_hi) return "integer in " + std::to_string(b.lo) + " .. " + std::to_string(b.hi);
  if (has_lo) return "integer ≥ " + std::to_string(b.lo);
  if (has_hi) return "integer ≤ " + std::to_string(b.hi);
  return "integer";
}

std::string choice_type(const std::vector<std::string_view>& names) {
  std::string s;
  for (std::string_view n : names) s += (s.empty() ? "`\"" : " \\| `\"") + std::string(n) + "\"`";
  return s;
}

bool KeyInfo::has(std::string_view variant) const {
  if (only.empty() || variant.empty()) return true;
  std::size_t start = 0;
  while (start < only.size()) {
    const std::size_t end = std::min(only.find(' ', start), only.size());
    if (only.substr(start, end - start) == variant) return true;
    start = end + 1;
  }
  return false;
}

void Writer::section(std::string_view header) {
  if (!out_.empty()) out_ += '\n';
  out_ += std::string(header) + '\n';
}

void Writer::key(std::string_view k, const std::string& value, std::string_view comment) {
  out_ += std::string(k) + " = " + value;
  if (!comment.empty()) out_ += " # " + std::string(comment);
  out_ += '\n';
}

// --------------------------------------------------------------------------- directions

namespace {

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

} // namespace

Vec3 unit_vector(const Table& t, std::string_view key, Vec3 v) {
  if (v.cwiseAbs().maxCoeff() == 0)
    t.fail_value(key, "expected a non-zero vector (a direction; its length does not matter)");
  if (!std::isnormal(v.squaredNorm())) v /= v.cwiseAbs().maxCoeff(); // avoid under/overflow
  return canonical_unit(v);
}

// --------------------------------------------------------------------------- the keys

namespace {

// Placement attempts. A feed event gives up on the first particle that cannot be placed (the
// rest is owed to the next event), so beyond a few thousand attempts a full region only costs
// time: 1e9 attempts against a blocked inlet kept one event busy for minutes, deaf to SIGTERM.
// 10,000 attempts find a place with 99.99 % certainty wherever one in 1,000 random points is
// free, and bound an event against a full region to well under a second. The one-shot pack
// gets more (it also gives up at the first failure, once).
constexpr std::int64_t kMaxFeedAttempts = 10'000;
constexpr std::int64_t kMaxPackAttempts = 1'000'000;
constexpr std::int64_t kMaxBalanceSteps = 100'000'000;
constexpr std::int64_t kMaxInt64 = std::numeric_limits<std::int64_t>::max();

void non_empty(const Table& t, std::string_view key, const std::string& value) {
  if (value.empty()) t.fail_value(key, "expected a non-empty name");
}

// A real whose lower bound is another key of the same table (read before it).
template <class S>
Key<S> real_above(std::string_view name, double S::*m, double S::*floor, std::string type,
                  std::function<std::string(const S&)> meaning, Default<double> d,
                  std::string_view doc, bool allow_infinite = false) {
  Key<S> k = real<S>(name, m, {}, d, doc);
  k.info.type = std::move(type);
  k.read = [=](const Table& t, S& s) {
    const std::string text = meaning(s);
    const Bounds b{s.*floor, true, kInf, false, text, allow_infinite};
    detail::fill(t, name, d, s.*m, [&](std::optional<double> f) { return t.real(name, b, f); });
  };
  return k;
}

} // namespace

const std::vector<Key<Scene>>& run_keys() {
  static const std::vector<Key<Scene>> keys = [] {
    std::vector<Key<Scene>> v;
    v.push_back(text<Scene>("name", &Scene::name, "run name, used for output files",
                            Derived{"the deck's file stem"},
                            "a label for the run, written into the resolved deck and every "
                            "output file's stored deck; non-empty")
                    .then([](const Table& t, const Scene& s) { non_empty(t, "name", s.name); }));
    v.push_back(integer<Scene>("seed", &Scene::seed, {0, kMaxInt64, "random seed"}, 1,
                               "random seed (feed and pack placement)"));
    return v;
  }();
  return keys;
}

const std::vector<Key<Scene>>& domain_keys() {
  static const std::vector<Key<Scene>> keys = [] {
    std::vector<Key<Scene>> v;
    v.push_back(vector<Scene>("lo", &Scene::domain_lo, "lowest corner of the simulation box, m",
                              kRequired, "lowest corner of the simulation box, m"));
    v.push_back(vector<Scene>("hi", &Scene::domain_hi, "highest corner of the simulation box, m",
                              kRequired, "highest corner; `hi > lo` in every component")
                    .then([](const Table& t, const Scene& s) {
                      if (!(s.domain_lo.array() < s.domain_hi.array()).all())
                        t.fail_value("hi", "expected hi > lo in every component (domain.lo = " +
                                               vec_text(s.domain_lo) + ")");
                    }));
    return v;
  }();
  return keys;
}

const std::vector<Key<Scene>>& gravity_keys() {
  static const std::vector<Key<Scene>> keys = [] {
    std::vector<Key<Scene>> v;
    v.push_back(vector<Scene>("g", &Scene::gravity, "gravitational acceleration, m/s^2",
                              Vec3(0, 0, -9.81), "gravitational acceleration, m/s²"));
    return v;
  }();
  return keys;
}

const std::vector<Key<SpeciesSpec>>& species_table_keys() {
  using S = SpeciesSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(text<S>("name", &S::name, "species name, e.g. \"small\"", kRequired,
                        "unique, non-empty; referred to by `[[particle]]`")
                    .then([](const Table& t, const S& s) { non_empty(t, "name", s.name); }));
    v.push_back(real<S>("diameter", &S::diameter, positive("particle diameter in m"), kRequired,
                        "particle diameter, m"));
    v.push_back(real<S>("density", &S::density, positive("solid density in kg/m^3"), kRequired,
                        "solid density, kg/m³"));
    v.push_back(real<S>("youngs_modulus", &S::youngs_modulus, positive("Young's modulus in Pa"),
                        kRequired, "Young's modulus, Pa"));
    v.push_back(real<S>("poisson_ratio", &S::poisson_ratio,
                        {0, false, 0.5, true, "Poisson's ratio"}, kRequired, "Poisson's ratio"));
    v.push_back(real<S>("feed_fraction", &S::feed_fraction,
                        closed(0, 1, "volume fraction of this species in the feed"), kRequired,
                        "volume fraction of this species in the feed (and the pack); the "
                        "fractions of all species must sum to 1 within 1e-9"));
    return v;
  }();
  return keys;
}

const std::vector<Key<ContactSpec>>& contact_table_keys() {
  using S = ContactSpec;
  static const std::vector<Key<S>> keys = [] {
    const Bounds friction = closed(0, 2, "sliding friction coefficient");
    std::vector<Key<S>> v;
    v.push_back(choice<S>("normal", &S::normal, kNormalModels, NormalModel::HertzDamped,
                          "normal force; `\"hertz\"` has no damping"));
    v.push_back(real<S>("cn", &S::cn, closed(0, 1, "normal damping, fraction of critical"), 0.3,
                        "normal damping coefficient (Table 1 form); `segdem check` prints the "
                        "restitution it gives. Not written to the resolved deck when it comes "
                        "from `restitution`")
                    .written_if([](const S& c) { return c.restitution == 0; }));
    v.push_back(real<S>("restitution", &S::restitution,
                        {0, true, 1, false, "coefficient of restitution of a head-on impact"},
                        Derived{"none (`cn` is used)"},
                        "instead of `cn`: the coefficient of restitution e of a head-on impact, "
                        "for every pair and speed; segdem sets `cn` to give it with the deck's "
                        "`damping_root` and `clamp_normal` (the exact closed form without the "
                        "clamp; with the clamp, e ≥ 0.1196 for root 8, 0.1451 for root 6, from "
                        "the scale-free equation integrated numerically: physics.md 1.3). "
                        "Needs `normal = \"hertz_damped\"`; giving both `cn` and `restitution` "
                        "is an error")
                    .written_if([](const S& c) { return c.restitution > 0; })
                    .noted([](const S& c) { return "cn = " + shortest(c.cn); }));
    v.push_back(integer<S>("damping_root", &S::damping_root, {.meaning = "8 or 6"}, 8,
                           "the constant under the square root of the damping term")
                    .typed("`8` \\| `6`")
                    .then([](const Table& t, const S& c) {
                      if (c.damping_root != 6 && c.damping_root != 8)
                        t.fail_value("damping_root",
                                     "expected 8 or 6 (the constant under the square root of "
                                     "the damping term, physics.md 1.2)");
                    }));
    v.push_back(boolean<S>("clamp_normal", &S::clamp_normal, true,
                           "clamp the total normal force at ≥ 0 (no attraction)"));
    v.push_back(choice<S>(
        "tangential", &S::tangential, kTangentialModels, TangentialModel::Mindlin,
        "tangential force: Mindlin's law of Table 1 with its slip limit, or `\"linear\"`, the "
        "history spring of most DEM codes and of the literature (F_t = −k_t δ_t − 2 c_t √(m\\* "
        "k_t) u_t, k_t = 8 G\\* √(R\\* δ_n) = Mindlin's no-slip stiffness, capped at the Coulomb "
        "force μ·F_cn, or μ·max(F_n, 0) with `friction_normal = \"clamped\"` (LAMMPS and "
        "LIGGGHTS cap with the total normal force); at the cap the history is set to where "
        "spring and damping give the capped force; no δ_t,max), or off. `\"off\"` needs "
        "`[contact.rolling] model = \"off\"` (rolling resistance needs friction: any other pair "
        "of models is an error that lists the compiled laws)"));
    v.push_back(real<S>("ct", &S::ct, closed(0, 1, "tangential damping coefficient"), 0.3,
                        "tangential damping coefficient"));
    v.push_back(real<S>("mu_pp", &S::mu_pp, friction, 0.6, "sliding friction, particle–particle"));
    v.push_back(real<S>("mu_pw", &S::mu_pw, friction, 0.6, "sliding friction, particle–wall"));
    v.push_back(boolean<S>("rescale_history", &S::rescale_history, false,
                           "keep the length of the tangential history when it is rotated onto "
                           "the new tangent plane"));
    v.push_back(choice<S>(
        "friction_normal", &S::friction_normal, kFrictionNormals, FrictionNormal::Elastic,
        "normal force of the Coulomb limit μ·N: `\"elastic\"` N = F_cn (Table 1); "
        "`\"clamped\"` N = max(F_n, 0) — the sliding force, the safety clip and the sliding "
        "test (the contact slides once the Mindlin spring force reaches μ·N; the history is "
        "truncated to where it equals μ·N). The Mindlin spring, its damping and the rolling "
        "torque use F_cn either way; a tensile F_n (`clamp_normal = false`) gives no friction "
        "(physics.md §1.4, §8.2)"));
    v.push_back(choice<S>("wall_material", &S::wall_material, kWallMaterials,
                          WallMaterial::SameAsParticles,
                          "walls made of the particle's material (E\\* = E/(2(1−ν²))), or rigid "
                          "(E\\* = E/(1−ν²))"));
    v.push_back(choice<S>("wall_arm", &S::wall_arm, kWallArms, WallArm::Material,
                          "lever arm of a wall contact (the tangential force's torque and the "
                          "contact-point velocity): by the wall material (R − δ/2 for "
                          "`\"same\"`, both bodies deform alike; R − δ for `\"rigid\"`), or "
                          "either one for any wall"));
    return v;
  }();
  return keys;
}

const std::vector<Key<ContactSpec>>& rolling_table_keys() {
  using S = ContactSpec;
  static const std::vector<Key<S>> keys = [] {
    const Bounds coefficient = closed(0, 0.5, "rolling friction mu_r / d");
    std::vector<Key<S>> v;
    v.push_back(choice<S>("model", &S::rolling, kRollingModels, RollingModel::ConstantTorque,
                          "rolling resistance (physics.md §1.5)"));
    v.push_back(real<S>("coefficient_pp", &S::rolling_coefficient_pp, coefficient, 0.025,
                        "μ_r / d for particle pairs"));
    v.push_back(real<S>("coefficient_pw", &S::rolling_coefficient_pw, coefficient, 0.025,
                        "μ_r / d for particle–wall contacts, using the particle's own d"));
    v.push_back(choice<S>("pair_rule", &S::rolling_pair_rule, kRollingPairRules,
                          RollingPairRule::ReducedDiameter,
                          "which d a mixed pair uses: 4 R\\* (equal to d for equal spheres) or "
                          "(d_a + d_b)/2"));
    v.push_back(choice<S>("normal_force", &S::rolling_normal, kFrictionNormals,
                          FrictionNormal::Elastic,
                          "normal force of the rolling torque μ_r·N: F_cn (Table 1), or "
                          "max(F_n, 0), the clamped total normal force"));
    v.push_back(boolean<S>("remove_twist", &S::rolling_remove_twist, true,
                           "the torque opposes the relative rotation without its twist about "
                           "the contact normal; `false`: the whole relative rotation, twist "
                           "included"));
    return v;
  }();
  return keys;
}

const std::vector<Key<WallSpec>>& wall_table_keys() {
  using S = WallSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(text<S>("name", &S::name, "wall name", Derived{"`\"wall<N>\"` (N = index from 0)"},
                        "unique, non-empty")
                    .then([](const Table& t, const S& w) { non_empty(t, "name", w.name); }));
    std::vector<std::string_view> names;
    for (const Choice<WallType>& c : kWallTypes) names.push_back(c.name);
    // Read first, by read_walls: it decides which other keys the table may have.
    v.push_back(custom<S>(
        {"type",
         choice_type(names),
         "*required*",
         "decides which other keys are allowed",
         true,
         {}},
        [](const Table&, S&) {},
        [](const S& w) { return toml_string(kWallTypes[w.shape.index()].name); }));
    return v;
  }();
  return keys;
}

const std::vector<Key<PlaneWall>>& plane_table_keys() {
  using S = PlaneWall;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(vector<S>("point", &S::point, "a point on the plane, m", kRequired,
                          "a point on the plane, m"));
    v.push_back(vector<S>("normal", &S::normal, "normal pointing to the particle side", kRequired,
                          "towards the particle side; normalised", true));
    v.push_back(real<S>("inner_radius", &S::inner_radius,
                        non_negative("inner radius of the annulus around point, m"), 0.0,
                        "annulus inner radius around `point`, m"));
    v.push_back(real_above<S>(
        "outer_radius", &S::outer_radius, &S::inner_radius, "real > inner_radius, or `inf`",
        [](const S&) { return "outer radius of the annulus around point in m; inf: unbounded"; },
        kInf, "annulus outer radius, m", true));
    for (Key<S>& k : v) k.info.only = "plane";
    return v;
  }();
  return keys;
}

const std::vector<Key<ConeWall>>& cone_table_keys() {
  using S = ConeWall;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(vector<S>("bottom_center", &S::bottom_center, "centre of the narrow bottom end, m",
                          kRequired, "centre of the narrow (bottom) end, m"));
    v.push_back(vector<S>("axis", &S::axis, "axis, pointing up from the bottom",
                          Vec3(Vec3::UnitZ()), "points up from the bottom; normalised", true));
    v.push_back(real<S>("bottom_radius", &S::bottom_radius,
                        non_negative("radius of the bottom (outlet) in m"), kRequired,
                        "radius at the bottom (the outlet), m"));
    v.push_back(real_above<S>(
        "top_radius", &S::top_radius, &S::bottom_radius, "real > bottom_radius",
        [](const S& c) {
          return "radius of the top in m; a hopper is wider at the top than its "
                 "bottom_radius = " +
                 shortest(c.bottom_radius);
        },
        kRequired, "radius at the top, m"));
    v.push_back(real<S>("height", &S::height, positive("height along the axis, m"), kRequired,
                        "along the axis, m"));
    for (Key<S>& k : v) k.info.only = "cone";
    return v;
  }();
  return keys;
}

const std::vector<Key<CylinderWall>>& cylinder_table_keys() {
  using S = CylinderWall;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(vector<S>("bottom_center", &S::bottom_center, "centre of the bottom end, m",
                          kRequired, "centre of the bottom end, m"));
    v.push_back(vector<S>("axis", &S::axis, "axis, pointing up from the bottom",
                          Vec3(Vec3::UnitZ()), "points up from the bottom; normalised", true));
    v.push_back(real<S>("radius", &S::radius, positive("radius in m"), kRequired, "m"));
    v.push_back(real<S>("height", &S::height, positive("height along the axis, m"), kRequired,
                        "along the axis, m"));
    for (Key<S>& k : v) k.info.only = "cylinder";
    return v;
  }();
  return keys;
}

const std::vector<Key<FeedSpec>>& feed_table_keys() {
  using S = FeedSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(choice<S>("shape", &S::shape, kInletShapes, kRequired,
                          "inlet shape; decides which size keys are allowed"));
    v.push_back(vector<S>("center", &S::center,
                          "centre of the bottom face of the insertion region, m", kRequired,
                          "centre of the bottom face of the insertion region, m"));
    v.push_back(real<S>("diameter", &S::diameter, positive("diameter of the circular inlet, m"),
                        kRequired, "inlet diameter, m")
                    .only("circle"));
    v.push_back(real<S>("length", &S::length, positive("slot extent along x, m"), kRequired,
                        "slot extent along x, m")
                    .only("slot"));
    v.push_back(real<S>("width", &S::width, positive("slot extent along y, m"), kRequired,
                        "slot extent along y, m")
                    .only("slot"));
    v.push_back(choice<S>("placement", &S::placement, kFeedPlacements, FeedPlacement::Center,
                          "where in the inlet a particle is placed: `\"center\"`, only the "
                          "centre inside the inlet's `diameter` (or `length` × `width`), as "
                          "LIGGGHTS and LAMMPS insert (a sphere may then reach its radius beyond "
                          "the edge); `\"whole_sphere\"`, the whole sphere inside it, so a 10 mm "
                          "inlet confines the centres of 5 mm spheres to 2.5 mm (the default "
                          "before 2026-12-25)"));
    v.push_back(choice<S>("order", &S::order, kFeedOrders, FeedOrder::LargestFirst,
                          "the order in which an event places what it owes: "
                          "`\"largest_first\"`, every particle of the largest species first "
                          "(as LIGGGHTS inserts a discrete distribution), so the large spheres "
                          "find room anywhere in the inlet; `\"interleaved\"`, the species "
                          "in the order the volume-fraction tracking draws them (the default "
                          "before 2026-12-25). Either way the event's species counts are the "
                          "same and the long-run mix tracks `feed_fraction` (docs/physics.md "
                          "6)"));
    v.push_back(real<S>("region_height", &S::region_height,
                        positive("height of the insertion region, m"), kRequired,
                        "height of the insertion region above `center`, m"));
    v.push_back(real<S>("mass_rate", &S::mass_rate, positive("feed rate in kg/s"), kRequired,
                        "feed rate, kg/s"));
    v.push_back(vector<S>("velocity", &S::velocity, "initial velocity of inserted particles, m/s",
                          Vec3(Vec3::Zero()), "initial velocity of inserted particles, m/s"));
    v.push_back(real<S>("start_time", &S::start_time,
                        non_negative("simulated time when feeding starts, s"), 0.0,
                        "simulated time at which feeding starts, s: the first event is at "
                        "`start_time`, and every event inserts the mass of the interval it "
                        "opens (`mass_rate × interval`, less what earlier events owed)"));
    v.push_back(real<S>("interval", &S::interval, positive("simulated s between insertion events"),
                        Derived{"`20 * dt`"}, "simulated time between insertion events, s"));
    v.push_back(integer<S>("target_count", &S::target_count,
                           {0, kMaxInt64, "stop after this many particles; 0: no limit"},
                           {0, "no limit"}, "stop after this many particles"));
    v.push_back(real<S>("target_mass", &S::target_mass,
                        non_negative("stop after this mass in kg; 0: no limit"), {0.0, "no limit"},
                        "stop after this mass, kg")
                    .then([](const Table& t, const S& f) {
                      if (f.target_count > 0 || f.target_mass > 0) return;
                      const std::string given = t.has("target_count")  ? t.quoted("target_count")
                                                : t.has("target_mass") ? t.quoted("target_mass")
                                                                       : t.where() + ": [feed]";
                      fail(given + ": expected feed.target_count > 0 or feed.target_mass > 0 "
                                   "(when the feed stops), got neither");
                    }));
    v.push_back(integer<S>("max_attempts", &S::max_attempts,
                           {1, kMaxFeedAttempts, "placement attempts per particle per event"}, 2000,
                           "placement attempts per particle per event (a particle that finds no "
                           "place ends the event for the particles drawn after it, which are owed "
                           "to the next event: more attempts only cost time in a full region). 50 "
                           "(the default "
                           "before 2026-12-25) jams a still 10 mm column of the paper's mixture "
                           "at a solid fraction of ~0.2, 2000 at ~0.3 (docs/physics.md 6)"));
    return v;
  }();
  return keys;
}

const std::vector<Key<PackSpec>>& pack_table_keys() {
  using S = PackSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(integer<S>("count", &S::count, {1, kMaxInt64, "number of particles to place"},
                           kRequired, "number of particles"));
    v.push_back(vector<S>("lo", &S::lo, "lowest corner of the packing box, m", kRequired,
                          "lowest corner of the packing box, inside the domain, m"));
    v.push_back(vector<S>("hi", &S::hi, "highest corner of the packing box, m", kRequired,
                          "highest corner, inside the domain, with `hi > lo`, m")
                    .then([](const Table& t, const S& p) {
                      if (!(p.lo.array() < p.hi.array()).all())
                        t.fail_value("hi", "expected hi > lo in every component (pack.lo = " +
                                               vec_text(p.lo) + ")");
                    }));
    v.push_back(integer<S>("max_attempts", &S::max_attempts,
                           {1, kMaxPackAttempts, "placement attempts per particle"}, 200,
                           "placement attempts per particle"));
    v.push_back(vector<S>("velocity", &S::velocity, "initial velocity of packed particles, m/s",
                          Vec3(Vec3::Zero()), "initial velocity, m/s"));
    return v;
  }();
  return keys;
}

const std::vector<Key<InitSpec>>& init_table_keys() {
  using S = InitSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    // Both are read by read_init (deck_init.cpp): the path is resolved and the file loaded.
    v.push_back(custom<S>(
                    {"from",
                     "string",
                     "*required*",
                     "path of the file. **A relative path is taken from the directory of the deck "
                     "file**, not from the current directory; with `--set init.from=...` it is "
                     "taken from the current directory. Absolute paths are used as they are. The "
                     "resolved deck writes the resolved absolute path",
                     false,
                     {}},
                    [](const Table&, S&) {}, [](const S& i) { return toml_string(i.path); })
                    .noted([](const S& i) {
                      std::string written = i.from;
                      std::replace_if(
                          written.begin(), written.end(),
                          [](char c) { return c == '\n' || c == '\r'; }, ' ');
                      return "as written: " + written;
                    }));
    v.push_back(custom<S>(
                    {"sha256",
                     "string",
                     "none",
                     "the SHA-256 of the file's bytes; when given, a file with other "
                     "content is refused. The resolved deck always writes it",
                     true,
                     {}},
                    [](const Table&, S&) {}, [](const S& i) { return toml_string(i.sha256); })
                    .noted([](const S& i) {
                      return std::to_string(i.particles.size()) + " particles, step " +
                             std::to_string(i.step);
                    }));
    return v;
  }();
  return keys;
}

const std::vector<Key<ParticleSpec>>& particle_table_keys() {
  using S = ParticleSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    // The name is matched against the [[species]] by read_particles and written by the
    // resolved-deck writer, which know the species.
    v.push_back(custom<S>(
                    {"species", "string", "*required*", "the `name` of a `[[species]]`", true, {}},
                    [](const Table&, S&) {}, [](const S&) { return std::string(); })
                    .written_if([](const S&) { return false; }));
    v.push_back(vector<S>("position", &S::position, "centre of the particle, m", kRequired,
                          "centre, m; the whole sphere must lie inside the domain"));
    v.push_back(vector<S>("velocity", &S::velocity, "velocity, m/s", Vec3(Vec3::Zero()), "m/s"));
    v.push_back(vector<S>("omega", &S::omega, "angular velocity, rad/s", Vec3(Vec3::Zero()),
                          "angular velocity, rad/s"));
    v.push_back(boolean<S>("allow_overlap", &S::allow_overlap, false,
                           "accept an overlap with an earlier `[[particle]]` or a wall; without "
                           "it, overlapping or coincident explicit particles are a deck error (two "
                           "coincident spheres have no contact normal: NaN from the first step), "
                           "and so is a particle in or behind a wall")
                    .written_if([](const S& p) { return p.allow_overlap; }));
    return v;
  }();
  return keys;
}

const std::vector<Key<TimeSpec>>& time_table_keys() {
  using S = TimeSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    // dt is read by read_time once the others are known: "auto" needs the species' t_R.
    v.push_back(custom<S>(
                    {"dt",
                     "real > 0, or `\"auto\"`",
                     "`\"auto\"`",
                     "time step, s; `\"auto\"` = `rayleigh_fraction` × t_R(min)",
                     true,
                     {}},
                    [](const Table&, S&) {},
                    [](const S& t) { return t.dt_auto ? toml_string("auto") : toml_number(t.dt); })
                    .noted([](const S& t) {
                      return t.dt_auto ? "resolved: " + shortest(t.dt) + " s" : std::string();
                    }));
    v.push_back(real<S>(
        "rayleigh_fraction", &S::rayleigh_fraction,
        {0, true, 1, false, "dt as a fraction of the smallest Rayleigh time, for dt = \"auto\""},
        0.2, "used with `dt = \"auto\"`"));
    v.push_back(real<S>("duration", &S::duration, positive("simulated time in s"), kRequired,
                        "simulated time, s; `duration / dt` may not exceed 1e12 steps")
                    .not_physics());
    v.push_back(boolean<S>("allow_large_dt", &S::allow_large_dt, false,
                           "accept dt > 0.5 t_R(min) (it then gives a warning)"));
    return v;
  }();
  return keys;
}

const std::vector<Key<NeighborSpec>>& neighbor_table_keys() {
  using S = NeighborSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(real<S>("skin", &S::skin, positive("neighbour-list skin in m"),
                        Derived{"0.25 × smallest diameter"}, "neighbour-list skin, m"));
    v.push_back(
        real<S>("cell_size", &S::cell_size,
                non_negative("cell edge in m; 0 chooses largest diameter + skin"),
                {0.0, "automatic"},
                "cell edge, m; if not 0, it must be ≥ largest diameter + skin. Automatic: "
                "largest diameter + skin, or 1.5 × largest diameter + skin when a `[feed]` is "
                "on (the cell edge caps how far a fast particle may move between neighbour "
                "list updates, so a falling stream updates less often; the wider cells "
                "thicken the ghost layer). Results do not depend on it")
            .noted([](const S& n) {
              return n.cell_size == 0 ? "automatic: largest diameter + skin" : "";
            }));
    return v;
  }();
  return keys;
}

const std::vector<Key<OutputSpec>>& output_table_keys() {
  using S = OutputSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(real<S>("progress_interval", &S::progress_interval,
                        positive("wall-clock seconds between progress lines"), 10.0,
                        "wall-clock seconds between progress lines"));
    v.push_back(boolean<S>("final_state", &S::final_state, true, "write the final state"));
    v.push_back(real<S>("snapshot_interval", &S::snapshot_interval,
                        non_negative("simulated s between snapshots; 0: none"), {0.0, "none"},
                        "simulated seconds between snapshots"));
    v.push_back(boolean<S>("snapshot_forces", &S::snapshot_forces, false,
                           "also write `/particles/all/force` and `torque` into every snapshot"));
    for (Key<S>& k : v) k.info.physics = false;
    return v;
  }();
  return keys;
}

const std::vector<Key<CheckpointSpec>>& checkpoint_table_keys() {
  using S = CheckpointSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(real<S>("interval", &S::interval,
                        non_negative("simulated s between checkpoints; 0: none"), {0.0, "none"},
                        "simulated seconds between checkpoints"));
    v.push_back(real<S>("wall_interval", &S::wall_interval,
                        non_negative("wall-clock s between checkpoints; 0: none"), {0.0, "none"},
                        "wall-clock seconds between checkpoints"));
    for (Key<S>& k : v) k.info.physics = false;
    return v;
  }();
  return keys;
}

const std::vector<Key<BalanceSpec>>& balance_table_keys() {
  using S = BalanceSpec;
  static const std::vector<Key<S>> keys = [] {
    std::vector<Key<S>> v;
    v.push_back(choice<S>("method", &S::method, kBalanceMethods, BalanceMethod::Metis,
                          "`static`: fixed slabs along the longer horizontal axis; `sfc`: "
                          "equal-work runs of a Hilbert curve through the cells; `metis`: METIS "
                          "k-way partition of the cell graph (the space-filling curve if METIS "
                          "fails)"));
    v.push_back(real<S>("threshold", &S::threshold,
                        {1, false, kInf, false,
                         "max/mean per-rank work that triggers a "
                         "repartition"},
                        1.10,
                        "repartition when the imbalance (max/mean per-rank work) exceeds this"));
    v.push_back(integer<S>("check_every", &S::check_every,
                           {1, kMaxBalanceSteps, "steps between imbalance measurements"}, 100,
                           "steps between imbalance measurements (one all-gather each)"));
    v.push_back(integer<S>("min_interval", &S::min_interval,
                           {1, kMaxBalanceSteps, "steps at least between repartitions"}, 500,
                           "steps at least between two repartitions"));
    v.push_back(boolean<S>("cost_check", &S::cost_check, true,
                           "weigh the predicted gain against the cost of a rebalance; `false` "
                           "repartitions whenever the threshold is passed and the new map is "
                           "better (for comparisons and tests)"));
    for (Key<S>& k : v) k.info.physics = false;
    return v;
  }();
  return keys;
}

// ----------------------------------------------------------------------- the sections

namespace {

template <class S>
std::vector<KeyInfo> infos(const std::vector<Key<S>>& keys) {
  std::vector<KeyInfo> out;
  for (const Key<S>& k : keys) out.push_back(k.info);
  return out;
}

template <class S, class... More>
std::vector<KeyInfo> infos(const std::vector<Key<S>>& keys, const More&... more) {
  std::vector<KeyInfo> out = infos(keys);
  for (const std::vector<KeyInfo>& m : {infos(more)...}) out.insert(out.end(), m.begin(), m.end());
  return out;
}

SectionInfo make(std::string_view path, bool array, std::vector<KeyInfo> keys) {
  SectionInfo s{path, array, std::move(keys), {}};
  for (const KeyInfo& k : s.keys)
    if (std::find(s.names.begin(), s.names.end(), k.name) == s.names.end())
      s.names.push_back(k.name);
  return s;
}

std::vector<SectionInfo> build_sections() {
  std::vector<SectionInfo> v;
  v.push_back(make("run", false, infos(run_keys())));
  v.push_back(make("domain", false, infos(domain_keys())));
  v.push_back(make("gravity", false, infos(gravity_keys())));
  v.push_back(make("species", true, infos(species_table_keys())));
  v.push_back(make("contact", false, infos(contact_table_keys())));
  v.push_back(make("contact.rolling", false, infos(rolling_table_keys())));
  v.push_back(
      make("wall", true,
           infos(wall_table_keys(), plane_table_keys(), cone_table_keys(), cylinder_table_keys())));
  v.push_back(make("feed", false, infos(feed_table_keys())));
  v.push_back(make("pack", false, infos(pack_table_keys())));
  v.push_back(make("init", false, infos(init_table_keys())));
  v.push_back(make("particle", true, infos(particle_table_keys())));
  v.push_back(make("time", false, infos(time_table_keys())));
  v.push_back(make("neighbor", false, infos(neighbor_table_keys())));
  v.push_back(make("output", false, infos(output_table_keys())));
  v.push_back(make("checkpoint", false, infos(checkpoint_table_keys())));
  v.push_back(make("balance", false, infos(balance_table_keys())));
  // A sub-section is a key of its parent.
  for (SectionInfo& parent : v)
    for (const SectionInfo& child : v)
      if (child.path.size() > parent.path.size() + 1 &&
          child.path.substr(0, parent.path.size()) == parent.path &&
          child.path[parent.path.size()] == '.')
        parent.names.push_back(child.path.substr(parent.path.size() + 1));
  SectionInfo root{"", false, {}, {}};
  for (const SectionInfo& s : v)
    if (s.path.find('.') == std::string_view::npos) root.names.push_back(s.path);
  v.insert(v.begin(), std::move(root));
  return v;
}

// The names of a section's keys that a table of `variant` has.
std::vector<std::string_view> names_for(std::string_view section, std::string_view variant) {
  const SectionInfo* s = find_section(section);
  std::vector<std::string_view> out;
  for (const KeyInfo& k : s->keys)
    if (k.has(variant) && std::find(out.begin(), out.end(), k.name) == out.end())
      out.push_back(k.name);
  return out;
}

} // namespace

const std::vector<SectionInfo>& sections() {
  static const std::vector<SectionInfo> all = build_sections();
  return all;
}

const SectionInfo* find_section(std::string_view path) {
  for (const SectionInfo& s : sections())
    if (s.path == path) return &s;
  return nullptr;
}

Keys section_keys(std::string_view section) {
  const SectionInfo* s = find_section(section);
  return s ? Keys(s->names) : Keys();
}

Keys wall_keys(std::optional<WallType> type) {
  static const std::vector<std::string_view> by_type[] = {
      names_for("wall", "plane"), names_for("wall", "cone"), names_for("wall", "cylinder")};
  if (!type) return section_keys("wall");
  return by_type[static_cast<int>(*type)];
}

Keys feed_keys(std::optional<InletShape> shape) {
  static const std::vector<std::string_view> by_shape[] = {names_for("feed", "circle"),
                                                           names_for("feed", "slot")};
  if (!shape) return section_keys("feed");
  return by_shape[static_cast<int>(*shape)];
}

bool is_array_section(std::string_view name) {
  const SectionInfo* s = find_section(name);
  return s && s->array;
}

// A section whose keys are all outside is named as a whole ("output"), so that a key of an
// older or newer version of the section compares as outside too.
const std::vector<std::string>& non_physics_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> v;
    for (const SectionInfo& s : sections()) {
      const auto outside = [](const KeyInfo& k) { return !k.physics; };
      if (!s.keys.empty() && std::all_of(s.keys.begin(), s.keys.end(), outside)) {
        v.emplace_back(s.path);
        continue;
      }
      for (const KeyInfo& k : s.keys)
        if (!k.physics) v.push_back(std::string(s.path) + "." + std::string(k.name));
    }
    return v;
  }();
  return keys;
}

} // namespace segdem::deck
