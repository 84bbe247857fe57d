// derived_report: the numbers `segdem check` prints so a deck can be judged before it runs.
// Every material number comes from MaterialTable; this file only arranges and estimates.
#include "deck_internal.hpp"
#include "segdem/feed_column.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace segdem {

namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string count(double n) {
  return std::to_string(std::llround(n));
}

using Row = std::vector<std::string>;

// Rows as aligned columns, two spaces apart, each line indented by two.
std::string columns(const std::vector<Row>& rows) {
  std::vector<std::size_t> width;
  for (const Row& r : rows) {
    width.resize(std::max(width.size(), r.size()));
    for (std::size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  }
  std::string out;
  for (const Row& r : rows) {
    std::string line = " ";
    for (std::size_t i = 0; i < r.size(); ++i)
      line += " " + r[i] + std::string(i + 1 < r.size() ? width[i] - r[i].size() + 1 : 0, ' ');
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  return out;
}

using Contact = deck::ContactType;

std::vector<Contact> contacts(const Scene& s, const MaterialTable& m) {
  return deck::contact_types(s, m);
}

int smallest_species(const Scene& s) {
  int best = 0;
  for (std::size_t a = 1; a < s.species.size(); ++a)
    if (s.species[a].diameter < s.species[static_cast<std::size_t>(best)].diameter)
      best = static_cast<int>(a);
  return best;
}

std::string species_section(const Scene& s, const MaterialTable& m) {
  std::vector<Row> rows{{"species", "d [m]", "rho [kg/m3]", "mass [kg]", "inertia [kg m2]",
                         "t_R [s]", "feed vol. fraction"}};
  for (int a = 0; a < m.n_species(); ++a) {
    const SpeciesSpec& sp = s.species[static_cast<std::size_t>(a)];
    const SpeciesConstants& c = m.species(a);
    rows.push_back({sp.name, num(sp.diameter), num(sp.density), num(c.mass), num(c.inertia),
                    num(c.rayleigh_time), num(sp.feed_fraction)});
  }
  return "Species\n" + columns(rows);
}

std::string rolling_rule(const ContactSpec& c) {
  if (c.rolling == RollingModel::Off) return "rolling friction off: mu_r = 0";
  const std::string pairs = c.rolling_pair_rule == RollingPairRule::ReducedDiameter
                                ? "coefficient_pp x 4 R* (reduced_diameter)"
                                : "coefficient_pp x (d_a + d_b) / 2 (mean_diameter)";
  return "mu_r = " + pairs + " for pairs, coefficient_pw x d for walls (coefficients " +
         num(c.rolling_coefficient_pp) + ", " + num(c.rolling_coefficient_pw) + ")";
}

std::string pair_section(const Scene& s, const MaterialTable& m) {
  std::vector<Row> rows{{"contact", "R* [m]", "m* [kg]", "E* [Pa]", "mu_r [m]"}};
  for (const Contact& c : contacts(s, m))
    rows.push_back({c.label, num(c.constants->r_eff), num(c.constants->m_eff),
                    num(c.constants->e_eff), num(c.constants->rolling_length)});
  const std::string walls = s.contact.wall_material == WallMaterial::Rigid
                                ? "rigid walls: E*_wall = E / (1 - nu^2)"
                                : "walls of the particles' material: E*_wall = E / (2 (1 - nu^2))";
  return "Contact constants; " + walls + "\n" + columns(rows) + "  " + rolling_rule(s.contact) +
         "\n";
}

std::string time_section(const Scene& s, const MaterialTable& m) {
  const double t_r = m.min_rayleigh_time();
  const std::string how =
      s.time.dt_auto ? "auto: " + num(s.time.rayleigh_fraction) + " x t_R(min)" : "given";
  return "Time step\n" +
         columns({{"dt", num(s.time.dt) + " s", "(" + how + ")"},
                  {"t_R(min)", num(t_r) + " s",
                   "(species " +
                       s.species[static_cast<std::size_t>(deck::stiffest_species(m))].name + ")"},
                  {"dt / t_R(min)", num(s.time.dt / t_r), ""},
                  {"duration", num(s.time.duration) + " s",
                   "(" + num(s.time.duration / s.time.dt) + " steps)"}});
}

std::string impact_section(const Scene& s, const MaterialTable& m) {
  const deck::ImpactEstimate v = deck::impact_estimate(s);
  std::vector<Row> rows{{"contact", "t_c [s]", "steps/contact", "peak overlap/d", ""}};
  for (const Contact& c : contacts(s, m)) {
    const double t_c = MaterialTable::hertz_contact_time(*c.constants, v.speed);
    const double overlap = MaterialTable::hertz_peak_overlap(*c.constants, v.speed);
    const double steps = t_c / s.time.dt;
    rows.push_back({c.label, num(t_c), num(steps), num(overlap / c.d_small),
                    steps < deck::kMinStepsPerContact ? "FEW STEPS (< 10)" : ""});
  }
  const int a = smallest_species(s);
  const PairConstants& small = m.pair(a, a);
  const double t_c = MaterialTable::hertz_contact_time(small, v.speed);
  const double d = s.species[static_cast<std::size_t>(a)].diameter;
  const std::string walls = s.contact.wall_material == WallMaterial::Rigid
                                ? "rigid walls: E*_wall = E / (1 - nu^2)"
                                : "walls of the particles' material";
  return "Impact estimate (undamped Hertz, head-on at the impact speed; overlap / smaller d; " +
         walls + ")\n" + columns({{"impact speed", num(v.speed) + " m/s", v.how}}) + columns(rows) +
         "  " + s.species[static_cast<std::size_t>(a)].name + "-" +
         s.species[static_cast<std::size_t>(a)].name + " (smallest): " + num(t_c / s.time.dt) +
         " steps per contact, peak overlap " +
         num(MaterialTable::hertz_peak_overlap(small, v.speed) / d) + " d\n";
}

// Particle numbers of the feed mixture for `total` particles: N_k ~ phi_k / d_k^3.
std::vector<double> split_count(const Scene& s, double total) {
  double sum = 0;
  for (const SpeciesSpec& sp : s.species) sum += sp.feed_fraction / std::pow(sp.diameter, 3);
  std::vector<double> n;
  for (const SpeciesSpec& sp : s.species)
    n.push_back(total * sp.feed_fraction / std::pow(sp.diameter, 3) / sum);
  return n;
}

// Particle numbers of the feed mixture whose total mass is `mass`.
std::vector<double> split_mass(const Scene& s, double mass) {
  double density = 0; // of the solid mixture
  for (const SpeciesSpec& sp : s.species) density += sp.feed_fraction * sp.density;
  const double volume = mass / density;
  std::vector<double> n;
  for (const SpeciesSpec& sp : s.species)
    n.push_back(sp.feed_fraction * volume / (kPi / 6 * std::pow(sp.diameter, 3)));
  return n;
}

double sum(const std::vector<double>& v) {
  double t = 0;
  for (double x : v) t += x;
  return t;
}

Row count_row(const std::string& label, const std::vector<double>& n, const std::string& note) {
  Row r{label};
  for (double x : n) r.push_back(count(x));
  r.push_back(count(sum(n)));
  r.push_back(note);
  return r;
}

// The feed's particle numbers: it stops at whichever target it reaches first.
std::vector<double> feed_counts(const Scene& s, std::vector<Row>& rows) {
  const FeedSpec& f = s.feed;
  std::vector<double> by_count, by_mass;
  if (f.target_count > 0) by_count = split_count(s, static_cast<double>(f.target_count));
  if (f.target_mass > 0) by_mass = split_mass(s, f.target_mass);
  const bool both = !by_count.empty() && !by_mass.empty();
  const bool count_first = by_mass.empty() || (both && sum(by_count) <= sum(by_mass));
  const std::string first = both ? " (reached first)" : "";
  if (!by_count.empty())
    rows.push_back(count_row("feed (target_count)", by_count,
                             "N_k ~ phi_k / d_k^3" + (count_first ? first : "")));
  if (!by_mass.empty())
    rows.push_back(count_row("feed (target_mass)", by_mass,
                             "from " + num(f.target_mass) + " kg of the feed mixture" +
                                 (count_first ? "" : first)));
  return count_first ? by_count : by_mass;
}

std::string count_section(const Scene& s, double& total) {
  Row header{"source"};
  for (const SpeciesSpec& sp : s.species) header.push_back(sp.name);
  header.insert(header.end(), {"total", ""});
  std::vector<Row> rows{header};
  std::vector<double> all(s.species.size(), 0.0);
  const auto add = [&all](const std::vector<double>& n) {
    for (std::size_t k = 0; k < n.size(); ++k) all[k] += n[k];
  };
  if (s.feed.enabled) add(feed_counts(s, rows));
  if (s.pack.enabled) {
    const std::vector<double> n = split_count(s, static_cast<double>(s.pack.count));
    rows.push_back(count_row("pack", n, "feed mixture"));
    add(n);
  }
  if (s.init.enabled) {
    std::vector<double> n(s.species.size(), 0.0);
    for (const InitParticle& p : s.init.particles) n[static_cast<std::size_t>(p.species)] += 1;
    rows.push_back(count_row("[init]", n, "saved state"));
    add(n);
  }
  if (!s.particles.empty()) {
    std::vector<double> n(s.species.size(), 0.0);
    for (const ParticleSpec& p : s.particles) n[static_cast<std::size_t>(p.species)] += 1;
    rows.push_back(count_row("[[particle]]", n, ""));
    add(n);
  }
  rows.push_back(count_row("total", all, "(rounded)"));
  total = sum(all);
  return "Particles\n" + columns(rows);
}

// The solid fraction of the insertion region (feed_column.hpp), per species and in all.
std::string feed_column_rows(const Scene& s) {
  const FeedColumnLoad load = feed_column_load(s);
  Row head{"column solid fraction", "per event", "steady stream", "residence"};
  std::vector<Row> rows{head};
  const auto fraction = [](double x) { return std::isfinite(x) ? num(x) : "no room"; };
  const auto held = [&](double x, double residence) {
    return std::isfinite(residence) ? fraction(x) : "fills up";
  };
  for (std::size_t k = 0; k < s.species.size(); ++k)
    rows.push_back(
        {"  " + s.species[k].name, fraction(load.per_event[k]),
         held(load.in_column[k], load.residence_s[k]),
         std::isfinite(load.residence_s[k]) ? num(load.residence_s[k]) + " s" : "never leaves"});
  rows.push_back({"  all", fraction(load.per_event_total),
                  std::isfinite(load.in_column_total) ? num(load.in_column_total) : "fills up",
                  !(load.in_column_total <= kFeedColumnLimit)
                      ? "above the ~" + num(kFeedColumnLimit) + " random placement reaches"
                      : "(random placement reaches ~" + num(kFeedColumnLimit) + ")"});
  return columns(rows) +
         "  (solid volume over the prism the centres may occupy; the steady column holds the "
         "mass of the mean residence, its centres falling out of the region's bottom)\n";
}

std::string feed_section(const Scene& s) {
  if (!s.feed.enabled) return {};
  const FeedSpec& f = s.feed;
  std::vector<double> n;
  std::vector<Row> ignored;
  n = feed_counts(s, ignored);
  double mass = 0;
  for (std::size_t k = 0; k < n.size(); ++k)
    mass += n[k] * s.species[k].density * kPi / 6 * std::pow(s.species[k].diameter, 3);
  const double fill_end = f.start_time + mass / f.mass_rate;
  return "Feed\n" +
         columns(
             {{"mass rate", num(f.mass_rate) + " kg/s", ""},
              {"feed mass", num(mass) + " kg", "(of the target fill)"},
              {"feeding ends", num(fill_end) + " s",
               "(start_time + mass / mass_rate; duration " + num(s.time.duration) + " s)"},
              {"interval", num(f.interval) + " s",
               "(" + num(f.interval / s.time.dt) + " steps between insertions)"},
              {"rule",
               std::string(f.placement == FeedPlacement::Center ? "centre in the inlet"
                                                                : "whole sphere in the inlet") +
                   ", " + (f.order == FeedOrder::LargestFirst ? "largest first" : "interleaved"),
               "(feed.placement, feed.order; docs/physics.md 6)"}}) +
         feed_column_rows(s);
}

// Measured by segdem-bench on the stream scene (decks/bench-stream.toml, 30,000 particles, one
// core of the 2-core development VM, 2026-12-24): the cost of a particle-step in a dense,
// flowing bed. A fill is cheaper while the vessel is empty.
constexpr double kNsPerParticleStep = 110;

std::string cost_section(const Scene& s, double total) {
  const double steps = s.time.duration / s.time.dt;
  const double core_hours = total * steps * kNsPerParticleStep * 1e-9 / 3600;
  return "Cost estimate\n" +
         columns({{"particle-steps", num(total * steps),
                   "= N_total " + count(total) + " x duration / dt " + num(steps) +
                       " (an upper bound: assumes every particle is present from the start)"},
                  {"core-hours", num(core_hours),
                   "at " + num(kNsPerParticleStep) +
                       " ns per particle-step (segdem-bench on decks/bench-stream.toml, one core "
                       "of the development VM; measure yours with segdem-bench); divide by the "
                       "ranks for the wall time at full parallel efficiency"}});
}

} // namespace

// [init] from: the file, what it held and what the run starts with.
std::string init_section(const Scene& s) {
  const InitSpec& init = s.init;
  ParticleId max_id = -1;
  double ke = 0, top = -std::numeric_limits<double>::infinity();
  const MaterialTable m(s);
  for (const InitParticle& p : init.particles) {
    max_id = std::max(max_id, p.id);
    const SpeciesConstants& c = m.species(p.species);
    ke += 0.5 * c.mass * p.velocity.squaredNorm() + 0.5 * c.inertia * p.omega.squaredNorm();
    top = std::max(top, p.position.z() + c.radius);
  }
  std::string out = "Initial state ([init] from)\n";
  out += "  file " + init.path + "\n";
  out += "  " + std::string(init.format == "segdem-checkpoint" ? "checkpoint" : "snapshot") +
         " written at step " + std::to_string(init.step) + ", sha256 " + init.sha256 + "\n";
  out += "  " + count(static_cast<double>(init.particles.size())) +
         " particles, ids kept (largest " + std::to_string(max_id) +
         "; new particles number on from " + std::to_string(max_id + 1) + ")\n";
  out += "  kinetic energy " + num(ke) +
         " J, highest particle top z = " + (init.particles.empty() ? std::string("-") : num(top)) +
         " m\n";
  out += "  contact history is not carried: contacts re-form at the first step\n";
  return out;
}

std::string derived_report(const Scene& scene) {
  const MaterialTable materials(scene);
  double total = 0;
  std::string out = "Deck " + scene.name + " (" + scene.source_path + ")\n\n";
  out += species_section(scene, materials) + "\n";
  out += pair_section(scene, materials) + "\n";
  out += time_section(scene, materials) + "\n";
  out += impact_section(scene, materials) + "\n";
  if (scene.init.enabled) out += init_section(scene) + "\n";
  out += count_section(scene, total) + "\n";
  if (scene.feed.enabled) out += feed_section(scene) + "\n";
  out += cost_section(scene, total);
  return out;
}

namespace deck {

std::vector<ContactType> contact_types(const Scene& s, const MaterialTable& m) {
  std::vector<ContactType> out;
  const int n = m.n_species();
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b)
      out.push_back({s.species[a].name + "-" + s.species[b].name, &m.pair(a, b),
                     std::min(s.species[a].diameter, s.species[b].diameter), false});
  for (int a = 0; a < n; ++a)
    out.push_back({s.species[a].name + "-wall", &m.wall(a), s.species[a].diameter, true});
  return out;
}

namespace {

// The lowest point of a rim of radius r around `axis` at `centre`.
double rim_bottom(const Vec3& centre, const Vec3& axis, double r) {
  return centre.z() - r * std::sqrt(std::max(0.0, 1 - axis.z() * axis.z()));
}

// The lowest point a wall stops particles at, +inf for none; one case per wall type (a new
// type without one does not compile).
struct LowestPoint {
  double operator()(const ConeWall& c) const {
    return std::min(rim_bottom(c.bottom_center, c.axis, c.bottom_radius),
                    rim_bottom(c.bottom_center + c.height * c.axis, c.axis, c.top_radius));
  }
  double operator()(const CylinderWall& c) const {
    return std::min(rim_bottom(c.bottom_center, c.axis, c.radius),
                    rim_bottom(c.bottom_center + c.height * c.axis, c.axis, c.radius));
  }
  double operator()(const PlaneWall& p) const { // a horizontal plane only
    return std::abs(p.normal.z()) > 1 - 1e-9 ? p.point.z()
                                             : std::numeric_limits<double>::infinity();
  }
};

// The lowest point particles can fall to: the lowest rim of a cone or cylinder wall or a
// horizontal plane wall, not below the domain; the domain floor when there is none.
double floor_z(const Scene& s) {
  double z = std::numeric_limits<double>::infinity();
  for (const WallSpec& w : s.walls) z = std::min(z, std::visit(LowestPoint{}, w.shape));
  return std::isfinite(z) ? std::max(z, s.domain_lo.z()) : s.domain_lo.z();
}

} // namespace

// The expected normal impact speed: a particle starting at the feed (else the top of the pack
// box, else the highest explicit particle) falling to the floor: sqrt(v0^2 + 2 g h).
ImpactEstimate impact_estimate(const Scene& s) {
  const double g = s.gravity.norm(), floor = floor_z(s);
  double top = floor, v0 = 0;
  std::string from = "no feed, pack or particles";
  if (s.feed.enabled) {
    top = s.feed.center.z(), v0 = s.feed.velocity.norm(), from = "feed.center z";
  } else if (s.pack.enabled) {
    top = s.pack.hi.z(), v0 = s.pack.velocity.norm(), from = "pack.hi z";
  } else if (!s.particles.empty()) {
    // The [[particle]] that would hit hardest: its own speed and its height above the floor.
    from = "[[particle]] z";
    double hardest = -1;
    for (const ParticleSpec& p : s.particles) {
      const double v = p.velocity.norm(), fall = std::max(0.0, p.position.z() - floor);
      if (v * v + 2 * g * fall > hardest)
        hardest = v * v + 2 * g * fall, top = p.position.z(), v0 = v;
    }
  }
  const double h = std::max(0.0, top - floor);
  ImpactEstimate out;
  out.speed = std::sqrt(v0 * v0 + 2 * g * h);
  out.how = "sqrt(v0^2 + 2 g h) with v0 = " + num(v0) + " m/s, g = " + num(g) +
            " m/s2, h = " + num(h) + " m (" + from + " " + num(top) + " - lowest wall point " +
            num(floor) + ")";
  if (!(out.speed > 0)) {
    out.speed = 1;
    out.how = "no fall height: a reference speed of 1 m/s";
  }
  return out;
}

} // namespace deck

double expected_impact_speed(const Scene& scene) {
  return deck::impact_estimate(scene).speed;
}

namespace deck {

std::vector<ShortContact> short_contacts(const Scene& s, const MaterialTable& m, double speed) {
  std::vector<ShortContact> out;
  for (const ContactType& c : contact_types(s, m)) {
    if (c.wall && s.walls.empty()) continue; // no wall, no wall contact
    const double t_c = MaterialTable::hertz_contact_time(*c.constants, speed);
    if (t_c / s.time.dt < kMinStepsPerContact) out.push_back({c.label, t_c, t_c / s.time.dt});
  }
  return out;
}

} // namespace deck

} // namespace segdem
