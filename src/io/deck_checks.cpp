#include "deck_checks.hpp"

#include "segdem/feed_column.hpp"
#include "segdem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segdem::deck {

namespace {

// Each rank keeps a map of every cell (owner, work): beyond 1e8 cells that alone is gigabytes
// per rank. The paper's cone has 106,000 cells.
constexpr double kMaxCells = 1e8;
// Random close packing: no placement of equal spheres fills more of a box.
constexpr double kMaxPackFraction = 0.64;
// Random sequential placement, as [pack] does it, jams near 0.38 and slows down well before.
constexpr double kUsualPackFraction = 0.3;
constexpr double kManySnapshots = 10'000;

bool finite_positive(double x) {
  return std::isfinite(x) && x > 0;
}

bool finite_pair(const PairConstants& c) {
  return finite_positive(c.r_eff) && finite_positive(c.m_eff) && finite_positive(c.e_eff) &&
         finite_positive(c.g_eff) && finite_positive(c.hertz_k) && std::isfinite(c.damp_n) &&
         std::isfinite(c.damp_t) && std::isfinite(c.slip_ratio) && finite_positive(c.i_eff);
}

// The key of species `sp` most likely to blame for an overflow: the one furthest from the
// values of real granular materials.
std::string_view suspect(const SpeciesSpec& sp) {
  const double off_d = std::abs(std::log10(sp.diameter / 1e-3));
  const double off_rho = std::abs(std::log10(sp.density / 2e3));
  const double off_e = std::abs(std::log10(sp.youngs_modulus / 1e8));
  if (off_d >= off_rho && off_d >= off_e) return "diameter";
  return off_rho >= off_e ? "density" : "youngs_modulus";
}

void fail_species(const Table& t, const SpeciesSpec& sp, const std::string& what) {
  t.fail_value(suspect(sp),
               what + " (diameter " + approx(sp.diameter) + " m, density " + approx(sp.density) +
                   " kg/m^3, youngs_modulus " + approx(sp.youngs_modulus) +
                   " Pa): expected a diameter, density and Young's modulus whose mass, "
                   "stiffness and Rayleigh time are finite positive numbers");
}

} // namespace

void check_materials(const Table& root, const Scene& s) {
  const std::vector<Table> tables = root.tables("species");
  const double smallest_extent = (s.domain_hi - s.domain_lo).minCoeff();
  for (std::size_t i = 0; i < s.species.size(); ++i)
    if (!(s.species[i].diameter < smallest_extent))
      tables[i].fail_value("diameter", "expected a diameter smaller than the domain's smallest "
                                       "extent " +
                                           approx(smallest_extent) + " m");
  const MaterialTable m(s);
  const int n = m.n_species();
  for (int a = 0; a < n; ++a) {
    const SpeciesSpec& sp = s.species[static_cast<std::size_t>(a)];
    const SpeciesConstants& c = m.species(a);
    const Table& t = tables[static_cast<std::size_t>(a)];
    if (!finite_positive(c.mass) || !finite_positive(c.inertia))
      fail_species(t, sp, "the particle mass is " + approx(c.mass) + " kg");
    if (!finite_positive(c.rayleigh_time))
      fail_species(t, sp, "the Rayleigh time is " + approx(c.rayleigh_time) + " s");
    if (!finite_pair(m.wall(a)))
      fail_species(t, sp, "its contact with a wall has non-finite constants");
    for (int b = 0; b <= a; ++b)
      if (!finite_pair(m.pair(a, b)))
        fail_species(t, sp,
                     "its contact with species '" + s.species[static_cast<std::size_t>(b)].name +
                         "' has non-finite constants (R*, m*, E* or the damping)");
  }
}

void check_cell_count(const Table& root, const Scene& s) {
  const double edge = cell_edge(s);
  const Vec3 extent = s.domain_hi - s.domain_lo;
  double cells = 1;
  std::string dims;
  for (int i = 0; i < 3; ++i) { // CellGrid's rule, in double: its int dims would overflow
    const double along = std::max(1.0, std::floor(extent[i] / edge));
    cells *= along;
    dims += (i ? " x " : "") + approx(along);
  }
  if (cells <= kMaxCells) return;
  const Table neighbor = section(root, "neighbor", section_keys("neighbor"));
  const bool set = s.neighbor.cell_size > 0;
  const Table domain = section(root, "domain", section_keys("domain"));
  const std::string what = "the domain " + vec_text(s.domain_lo) + " .. " + vec_text(s.domain_hi) +
                           " m in cells of " + approx(edge) + " m is " + dims + " = " +
                           approx(cells) + " cells: expected at most " + approx(kMaxCells) +
                           " cells (every rank keeps a map of all cells); shrink [domain] to "
                           "the vessel" +
                           (set ? " or enlarge neighbor.cell_size" : "");
  if (set) neighbor.fail_value("cell_size", what);
  domain.fail_value("hi", what);
}

void check_feed_timing(const Table& root, Scene& s) {
  if (!s.feed.enabled) return;
  const Table t = *root.subtable("feed");
  const FeedSpec& f = s.feed;
  if (f.start_time >= s.time.duration) {
    // With nothing else to simulate the run would do nothing; with a bed it is a way to leave
    // the feed out (tools/make_reference does), said once.
    const bool other_particles = s.init.enabled || s.pack.enabled || !s.particles.empty();
    if (!other_particles)
      t.fail_value("start_time",
                   "expected start_time < time.duration = " + shortest(s.time.duration) +
                       " s: the feed would start after the run ends, and there is "
                       "no [init], [pack] or [[particle]]: nothing would run");
    s.warnings.push_back(t.quoted("start_time") +
                         ": start_time >= time.duration = " + shortest(s.time.duration) +
                         " s: the feed starts after the run ends (it inserts nothing)");
  }
  if (f.interval < s.time.dt * (1 - 1e-12))
    t.fail_value("interval", "expected interval >= time.dt = " + approx(s.time.dt) +
                                 " s (an insertion event happens at most once per step)");
}

void check_output_intervals(const Table& root, Scene& s) {
  const double dt = s.time.dt;
  const auto at_least_a_step = [dt](double interval) {
    return interval == 0 || interval >= dt * (1 - 1e-12);
  };
  const Table output = section(root, "output", section_keys("output"));
  if (!at_least_a_step(s.output.snapshot_interval))
    output.fail_value("snapshot_interval",
                      "expected 0 (no snapshots) or at least time.dt = " + approx(dt) + " s");
  const Table checkpoint = section(root, "checkpoint", section_keys("checkpoint"));
  if (!at_least_a_step(s.checkpoint.interval))
    checkpoint.fail_value("interval",
                          "expected 0 (none) or at least time.dt = " + approx(dt) + " s");
  if (s.output.snapshot_interval > 0) {
    const double count = s.time.duration / s.output.snapshot_interval;
    if (count > kManySnapshots)
      s.warnings.push_back(output.quoted("snapshot_interval") + ": " + approx(count) +
                           " snapshots in time.duration = " + shortest(s.time.duration) +
                           " s (one every " + approx(s.output.snapshot_interval / dt) +
                           " steps): each is a file of every particle");
  }
}

void check_pack_capacity(const Table& root, Scene& s) {
  if (!s.pack.enabled) return;
  const Table t = section(root, "pack", section_keys("pack"));
  // The feed mixture by number: N_k proportional to phi_k / d_k^3.
  double sum = 0;
  for (const SpeciesSpec& sp : s.species) sum += sp.feed_fraction / std::pow(sp.diameter, 3);
  const double mean_volume = std::numbers::pi / 6 / sum;
  const Vec3 box = s.pack.hi - s.pack.lo;
  const double box_volume = box.prod();
  const double fraction = static_cast<double>(s.pack.count) * mean_volume / box_volume;
  const std::string what = approx(static_cast<double>(s.pack.count)) +
                           " particles of the feed mixture (mean volume " + approx(mean_volume) +
                           " m^3) would fill " + approx(fraction) + " of the pack box (" +
                           approx(box_volume) + " m^3)";
  if (fraction > kMaxPackFraction)
    t.fail_value("count", what + ": expected at most " + approx(kMaxPackFraction) +
                              ", random close packing (a random placement stops near 0.3); "
                              "enlarge pack.lo/pack.hi or lower pack.count");
  if (fraction > kUsualPackFraction)
    s.warnings.push_back(t.quoted("count") + ": " + what + ", more than the ~" +
                         approx(kUsualPackFraction) +
                         " a random placement reaches: the pack will likely place fewer");
}

void check_feed_capacity(const Table& root, Scene& s) {
  if (!s.feed.enabled) return;
  const Table t = *root.subtable("feed");
  const FeedColumnLoad load = feed_column_load(s);
  const std::string where = t.quoted("mass_rate");
  if (load.no_room) {
    s.warnings.push_back(where + ": a fed species is wider than the inlet, so feed.placement = "
                                 "\"whole_sphere\" leaves its centres no room but the axis: use "
                                 "\"center\" or a wider inlet");
    return;
  }
  if (!std::isfinite(load.in_column_total)) {
    s.warnings.push_back(where +
                         ": the fed particles never fall out of the bottom of the "
                         "insertion region (gravity z " +
                         approx(s.gravity.z()) + " m/s^2, feed.velocity z " +
                         approx(s.feed.velocity.z()) +
                         " m/s): the region fills and the feed falls behind");
    return;
  }
  if (load.in_column_total > kFeedColumnLimit)
    s.warnings.push_back(where +
                         ": in a steady stream the insertion region holds a solid "
                         "fraction of " +
                         approx(load.in_column_total) + " (" + approx(load.per_event_total) +
                         " per event), more than the ~" + approx(kFeedColumnLimit) +
                         " random placement reaches in a narrow column: events will come short "
                         "and the feed fall behind; lower feed.mass_rate, or enlarge "
                         "feed.region_height or the inlet");
}

} // namespace segdem::deck
