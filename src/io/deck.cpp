// Reading a deck: parse the TOML, apply --set overrides, then validate section by section into a
// Scene. The sections with geometry (walls, feed, pack, particles) are in deck_geometry.cpp.
#include "segdem/io/deck.hpp"

#include "deck_checks.hpp"
#include "deck_geometry.hpp"
#include "deck_internal.hpp"
#include "deck_keys.hpp"
#include "segdem/contact/law_registry.hpp"
#include "segdem/materials.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace segdem {

using namespace deck;

namespace {

constexpr int kMaxSpecies = 8;
constexpr double kFractionTolerance = 1e-9;
constexpr double kStableDtFraction = 0.5; // dt above this many t_R(min) is an error
constexpr double kUsualDtFraction = 0.2;  // ... and above this many a warning
// duration / dt: beyond 1e12 steps no run can finish (days even for a single particle), and the
// step counter (int64) would overflow near 9.2e18 (1e30 steps ran 0 steps and "finished").
constexpr double kMaxSteps = 1e12;
constexpr std::uintmax_t kMaxDeckBytes = std::uintmax_t(16) << 20; // 16 MiB

void read_run(const Table& root, Scene& s) {
  const Table t = section(root, "run", section_keys("run"));
  s.name = std::filesystem::path(root.context().file()).stem().string();
  read_keys(t, run_keys(), s);
}

void read_domain(const Table& root, Scene& s) {
  require_section(root, "domain", "[domain] (the simulation box: lo = [x, y, z], hi = [x, y, z])");
  read_keys(section(root, "domain", section_keys("domain")), domain_keys(), s);
}

void read_gravity(const Table& root, Scene& s) {
  read_keys(section(root, "gravity", section_keys("gravity")), gravity_keys(), s);
}

SpeciesSpec read_one_species(const Table& t) {
  SpeciesSpec sp;
  read_keys(t, species_table_keys(), sp);
  return sp;
}

void check_fractions_sum(const std::vector<Table>& tables, const Scene& s) {
  double sum = 0;
  std::string terms;
  for (const SpeciesSpec& sp : s.species) {
    sum += sp.feed_fraction;
    terms += (terms.empty() ? "" : " + ") + shortest(sp.feed_fraction) + " (" + sp.name + ")";
  }
  if (std::abs(sum - 1.0) > kFractionTolerance)
    tables.back().fail_value("feed_fraction", "the feed fractions sum to " + shortest(sum) + " = " +
                                                  terms + ": expected a sum of 1 (within 1e-9)");
}

void read_species(const Table& root, Scene& s) {
  require_section(root, "species", "[[species]] (1 to 8 particle species)");
  const std::vector<Table> tables = root.tables("species");
  if (tables.empty() || tables.size() > kMaxSpecies)
    fail(root.where("species") + ": species: expected 1 to " + std::to_string(kMaxSpecies) +
         " [[species]] tables, got " + std::to_string(tables.size()));
  for (std::size_t i = 0; i < tables.size(); ++i) {
    Table t = tables[i];
    t.expect_keys(section_keys("species"));
    SpeciesSpec sp = read_one_species(t);
    for (std::size_t j = 0; j < i; ++j)
      if (s.species[j].name == sp.name)
        t.fail_value("name", "duplicate species name (species[" + std::to_string(j) + "] at " +
                                 tables[j].where("name") + " has it): expected unique names");
    s.species.push_back(sp);
  }
  check_fractions_sum(tables, s);
}

void read_rolling(const Table& contact, ContactSpec& c) {
  read_keys(section(contact, "rolling", section_keys("contact.rolling")), rolling_table_keys(), c);
}

// contact.restitution instead of cn: cn is the value that gives it with the deck's law.
void cn_from_restitution(const Table& t, ContactSpec& c) {
  if (t.has("cn"))
    t.fail_value("restitution",
                 "expected cn or restitution, not both (" + t.quoted("cn") + "): remove one");
  if (c.normal != NormalModel::HertzDamped)
    t.fail_value("restitution", "expected contact.normal = \"hertz_damped\" (restitution sets "
                                "its damping; \"hertz\" is undamped, e = 1)");
  if (!c.clamp_normal) {
    c.cn = cn_for_restitution_unclamped(c.restitution, c.damping_root);
    return;
  }
  const std::optional<double> cn = cn_for_restitution_clamped(c.restitution, c.damping_root);
  if (!cn)
    t.fail_value("restitution",
                 "with the normal force clamped at >= 0 (clamp_normal = true) the restitution is "
                 "at least " +
                     approx(restitution_clamped(1.0, c.damping_root)) +
                     " (cn = 1): expected a restitution in that range, or clamp_normal = false");
  c.cn = *cn;
}

void read_contact(const Table& root, Scene& s) {
  const Table t = section(root, "contact", section_keys("contact"));
  ContactSpec& c = s.contact;
  read_keys(t, contact_table_keys(), c);
  if (t.has("restitution")) cn_from_restitution(t, c);
  read_rolling(t, c);
  // `check` refuses what `run` cannot build (the law is chosen from the registry at set-up).
  if (!is_compiled_law(c))
    t.fail_value(t.has("tangential") ? "tangential" : "normal", unsupported_law_message(c));
}

// dt above 0.5 t_R(min) is an error unless allowed; above 0.2 t_R(min) a warning.
void check_dt_limit(const Table& t, Scene& s, double t_r, const std::string& species) {
  const TimeSpec& ts = s.time;
  const double ratio = ts.dt / t_r;
  const std::string key = ts.dt_auto && t.has("rayleigh_fraction") ? "rayleigh_fraction" : "dt";
  const std::string what = "dt = " + approx(ts.dt) + " s = " + approx(ratio) +
                           " t_R(min) (t_R(min) = " + approx(t_r) + " s, species '" + species +
                           "')";
  const double margin = 1 + 1e-12;
  if (ratio > kStableDtFraction * margin) {
    if (!ts.allow_large_dt)
      t.fail_value(key, what +
                            ": expected dt <= 0.5 t_R(min) = " + approx(kStableDtFraction * t_r) +
                            " s, the stability limit; set time.allow_large_dt = true to run "
                            "anyway");
    s.warnings.push_back(t.quoted(key) + ": " + what +
                         ", above the stability limit 0.5 t_R(min); running anyway because "
                         "time.allow_large_dt = true");
  } else if (ratio > kUsualDtFraction * margin) {
    s.warnings.push_back(t.quoted(key) + ": " + what +
                         ", above the usual 0.2 t_R(min): contacts of the smallest particles "
                         "get few steps (see steps/contact in segdem check)");
  }
}

// The number of steps must fit what a run can do. The message points at the key the user set
// last (a --set of time.dt or time.duration), else at duration.
void check_step_count(const Table& t, const Scene& s) {
  const TimeSpec& ts = s.time;
  const double steps = ts.duration / ts.dt;
  if (std::isfinite(steps) && steps <= kMaxSteps) return;
  std::string key = "duration";
  for (const Override& o : t.context().overrides())
    if (o.key == "time.duration" || (o.key == "time.dt" && !ts.dt_auto)) key = o.key.substr(5);
  t.fail_value(key, "time.duration / time.dt = " + shortest(ts.duration) + " s / " +
                        shortest(ts.dt) + " s = " + approx(steps) + " steps: expected at most " +
                        approx(kMaxSteps) + " steps (lengthen time.dt or shorten time.duration)");
}

void read_time(const Table& root, Scene& s) {
  require_section(root, "time", "[time] (duration = simulated time in s; dt)");
  const Table t = section(root, "time", section_keys("time"));
  TimeSpec& ts = s.time;
  read_keys(t, time_table_keys(), ts); // all but dt, which needs the species
  const toml::node* dt = t.find("dt");
  ts.dt_auto = !dt || dt->is_string();
  if (dt && dt->is_string() && dt->as_string()->get() != "auto")
    t.fail_value("dt", "expected a time step in s (> 0) or \"auto\"");
  const MaterialTable materials(s);
  const int stiffest = stiffest_species(materials);
  const double t_r = materials.species(stiffest).rayleigh_time;
  ts.dt = ts.dt_auto ? ts.rayleigh_fraction * t_r
                     : t.real("dt", positive("time step in s, or \"auto\""));
  check_dt_limit(t, s, t_r, s.species[static_cast<std::size_t>(stiffest)].name);
  check_step_count(t, s);
}

// Below one step per contact the contact is not integrated at all, and an overlap beyond the
// smaller diameter is no longer a contact between two spheres: both are errors.
void check_contacts_resolvable(const Table& root, const Table& t, Scene& s, const MaterialTable& m,
                               const ImpactEstimate& v) {
  const std::string key = s.time.dt_auto && t.has("rayleigh_fraction") ? "rayleigh_fraction" : "dt";
  for (const ContactType& c : contact_types(s, m)) {
    if (c.wall && s.walls.empty()) continue;
    const double t_c = MaterialTable::hertz_contact_time(*c.constants, v.speed);
    const double overlap = MaterialTable::hertz_peak_overlap(*c.constants, v.speed) / c.d_small;
    const std::string at =
        " at the estimated impact speed " + approx(v.speed) + " m/s (" + v.how + ")";
    if (t_c < s.time.dt) {
      const std::string what =
          c.label + " contacts last " + approx(t_c / s.time.dt) + " steps" + at;
      if (!s.time.allow_large_dt)
        t.fail_value(key, what + ": expected at least 1 step per contact, dt <= " + approx(t_c) +
                              " s (10 or more resolve the restitution; see steps/contact in "
                              "segdem check; time.allow_large_dt = true runs it anyway)");
      s.warnings.push_back(t.quoted(key) + ": " + what +
                           ": not even one step per contact; running anyway because "
                           "time.allow_large_dt = true");
    }
    if (overlap > 1) {
      // The material is what to change (a softer one gives the deeper overlap): name the
      // Young's modulus of the species of the smaller diameter.
      const std::vector<Table> species = root.tables("species");
      std::size_t k = 0;
      while (k + 1 < s.species.size() && s.species[k].diameter != c.d_small) ++k;
      species[k].fail_value("youngs_modulus", c.label + " impacts reach a peak overlap of " +
                                                  approx(overlap) + " times the smaller diameter" +
                                                  at +
                                                  ": expected an overlap below the diameter (a "
                                                  "stiffer material, or a lower impact speed)");
    }
  }
}

// Few steps per contact at the estimated impact speed, for any pair type and for the walls with
// their own stiffness (a rigid wall, twice the E*, shortens the contact by 2^(-2/5)): a warning.
// The Rayleigh-time guard above does not see the speed, the walls or the pair type. Run once
// the feed, pack and particles are known (they set the impact speed).
void check_steps_per_contact(const Table& root, Scene& s) {
  const Table t = section(root, "time", section_keys("time"));
  const MaterialTable materials(s);
  const ImpactEstimate v = impact_estimate(s);
  check_contacts_resolvable(root, t, s, materials, v);
  const std::vector<ShortContact> few = short_contacts(s, materials, v.speed);
  if (few.empty()) return;
  double t_min = few.front().t_c;
  std::string list;
  for (const ShortContact& c : few) {
    list += (list.empty() ? "" : ", ") + c.label + " " + approx(c.steps);
    t_min = std::min(t_min, c.t_c);
  }
  const std::string key = s.time.dt_auto && t.has("rayleigh_fraction") ? "rayleigh_fraction" : "dt";
  const std::string dt = s.time.dt_auto ? " (dt = " + approx(s.time.dt) + " s)" : "";
  s.warnings.push_back(
      t.quoted(key) + dt + ": fewer than " + approx(kMinStepsPerContact) +
      " steps per contact at the estimated impact speed " + approx(v.speed) +
      " m/s (undamped Hertz t_c / dt: " + list +
      "): restitution and energy loss of those impacts are off by several per cent "
      "(physics.md 2, 8.3); dt <= " +
      approx(t_min / kMinStepsPerContact) +
      " s resolves every contact type (see steps/contact in segdem check)");
}

void read_neighbor(const Table& root, Scene& s) {
  const Table t = section(root, "neighbor", section_keys("neighbor"));
  double d_min = s.species.front().diameter, d_max = d_min;
  for (const SpeciesSpec& sp : s.species) {
    d_min = std::min(d_min, sp.diameter);
    d_max = std::max(d_max, sp.diameter);
  }
  NeighborSpec& n = s.neighbor;
  n.skin = 0.25 * d_min; // the derived default
  read_keys(t, neighbor_table_keys(), n);
  const double smallest = d_max + n.skin;
  if (n.cell_size > 0 && n.cell_size < smallest * (1 - 1e-12))
    t.fail_value("cell_size", "expected cell_size >= largest diameter + skin = " + approx(d_max) +
                                  " + " + approx(n.skin) + " = " + approx(smallest) +
                                  " m, or 0 to choose it automatically");
}

void read_output(const Table& root, Scene& s) {
  read_keys(section(root, "output", section_keys("output")), output_table_keys(), s.output);
}

void read_checkpoint(const Table& root, Scene& s) {
  read_keys(section(root, "checkpoint", section_keys("checkpoint")), checkpoint_table_keys(),
            s.checkpoint);
}

void read_balance(const Table& root, Scene& s) {
  read_keys(section(root, "balance", section_keys("balance")), balance_table_keys(), s.balance);
}

toml::table parse_toml(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, std::string_view(name));
  } catch (const toml::parse_error& e) {
    const toml::source_position& at = e.source().begin;
    fail(name + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
         ": TOML syntax error: " + std::string(e.description()));
  }
}

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    fail("cannot open deck '" + path + "': " + std::strerror(EISDIR));
  // A device or a pipe (/dev/zero, /dev/urandom) would be read forever: only regular files, and
  // only of a size a deck can have.
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    fail("cannot read deck '" + path +
         "': not a regular file (a device, pipe or socket): " + "expected a TOML file");
  if (!ec && std::filesystem::is_regular_file(status)) {
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxDeckBytes)
      fail("cannot read deck '" + path + "': " + std::to_string(size) +
           " bytes: expected a deck of at most " + std::to_string(kMaxDeckBytes >> 20) +
           " MiB (a deck is a few kB)");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open deck '" + path + "': " + std::strerror(errno ? errno : ENOENT));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("cannot read deck '" + path + "': " + std::strerror(errno ? errno : EIO));
  return text.str();
}

} // namespace

namespace deck {

int stiffest_species(const MaterialTable& m) {
  int best = 0;
  for (int a = 1; a < m.n_species(); ++a)
    if (m.species(a).rayleigh_time < m.species(best).rayleigh_time) best = a;
  return best;
}

Scene build_scene(const Context& ctx, const toml::table& root_table) {
  Table root(ctx, root_table, "");
  root.expect_keys(section_keys(""));
  Scene s;
  read_run(root, s);
  read_domain(root, s);
  read_gravity(root, s);
  read_species(root, s);
  read_contact(root, s);
  check_materials(root, s);
  read_walls(root, s);
  read_init(root, s);
  read_time(root, s);
  read_neighbor(root, s);
  read_feed(root, s);
  check_cell_count(root, s);
  check_feed_capacity(root, s);
  read_pack(root, s);
  check_pack_capacity(root, s);
  read_particles(root, s);
  check_feed_timing(root, s);
  check_steps_per_contact(root, s);
  read_output(root, s);
  read_checkpoint(root, s);
  check_output_intervals(root, s);
  read_balance(root, s);
  return s;
}

} // namespace deck

Scene parse_deck(const std::string& text, const std::string& name,
                 const std::vector<std::string>& overrides) {
  Context ctx(name, text);
  toml::table root = parse_toml(text, name);
  apply_overrides(ctx, root, overrides);
  Scene scene = build_scene(ctx, root);
  scene.source_path = name;
  scene.resolved_toml = resolved_toml(scene, ctx);
  return scene;
}

Scene parse_stored_deck(const std::string& text, const std::string& name) {
  toml::table root = parse_toml(text, name);
  root.erase("init");
  std::ostringstream without_init;
  without_init << root;
  return parse_deck(without_init.str(), name);
}

Scene read_deck(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_deck(read_text(path), path, overrides);
}

} // namespace segdem
