#include "segdem/app/commands.hpp"
#include "segdem/app/impact_probe.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/materials.hpp"
#include "segdem/parallel/comm.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

namespace segdem {

namespace {

// The resolved deck to a new file (never replacing one), complete or not at all.
// The exit code: 0 written, 2 the file exists (it is never replaced), 4 the write failed.
int write_resolved_deck(const Scene& scene, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    std::cerr << "error: --write-resolved '" << path << "' exists; it is not replaced\n";
    return 2;
  }
  const std::string part = path + ".part";
  {
    std::ofstream out(part);
    out << scene.resolved_toml;
    out.close();
    if (!out) {
      fs::remove(part, ec);
      std::cerr << "error: --write-resolved: cannot write '" << path << "'\n";
      return 4;
    }
  }
  fs::rename(part, path, ec);
  if (ec) {
    std::cerr << "error: --write-resolved: cannot create '" << path << "': " << ec.message()
              << "\n";
    return 4;
  }
  return 0;
}

std::string fixed(const char* format, double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

// What the deck's dt costs each contact type in accuracy: the measurement of Table A of
// docs/accuracy-vs-cost.md, made here for this deck's law, materials, dt and impact speed.
std::string accuracy_section(const Scene& scene) {
  ErrorOptions o;
  o.speed = expected_impact_speed(scene);
  std::vector<ContactError> rows;
  try {
    rows = contact_errors(scene, scene.time.dt, o);
  } catch (const std::exception& e) {
    return "Per-contact accuracy at this dt: not measured (" + std::string(e.what()) + ")\n";
  }
  const ContactSpec& c = scene.contact;
  std::string out = "Per-contact accuracy at this dt (head-on and 45-degree impacts at " +
                    fixed("%.4g", o.speed) +
                    " m/s through the engine, against dt = t_R(min)/400; mean and worst over "
                    "contact phases 0, 1/4, 1/2, 3/4; docs/accuracy-vs-cost.md Table A)\n";
  if (c.normal == NormalModel::HertzDamped) {
    const std::string closed = fixed("%.4f", restitution_unclamped(c.cn, c.damping_root));
    out += "  cn " + fixed("%.6g", c.cn) + " (damping_root " + std::to_string(c.damping_root) +
           (c.restitution > 0 ? ", from contact.restitution = " + fixed("%.6g", c.restitution)
                              : std::string()) +
           ") gives e = " +
           (c.clamp_normal ? fixed("%.4f", restitution_clamped(c.cn, c.damping_root)) +
                                 " with the normal force clamped at >= 0 (the scale-free "
                                 "equation integrated, physics.md 1.3), " +
                                 closed + " by the closed form without the clamp"
                           : closed + " by the closed form (no clamp, physics.md 1.3)") +
           "; measured, with this deck's law:\n";
  }
  char line[256];
  std::snprintf(line, sizeof line, "  %-14s %9s %7s %17s %17s %17s %19s\n", "contact", "e", "steps",
                "e error mean/max", "t_c error", "peak overlap err", "45-deg loss error");
  out += line;
  for (const ContactError& r : rows) {
    if (!r.separated) {
      out += "  " + r.label +
             ": the impact does not end within 20 Hertz contact times (the "
             "damping holds the bodies together); no errors measured\n";
      continue;
    }
    if (r.finer_than_reference) {
      out += "  " + r.label + ": e " + fixed("%.5f", r.restitution) + ", " +
             fixed("%.0f", r.steps_per_contact) +
             " steps per contact: dt is at or below the converged step, errors not measured\n";
      continue;
    }
    std::snprintf(line, sizeof line,
                  "  %-14s %9.5f %7.1f %8.1e/%-8.1e %8.1e/%-8.1e %8.1e/%-8.1e %9.1e/%-9.1e\n",
                  r.label.c_str(), r.restitution, r.steps_per_contact, r.e_mean, r.e_worst,
                  r.tc_mean, r.tc_worst, r.overlap_mean, r.overlap_worst, r.loss_mean,
                  r.loss_worst);
    out += line;
  }
  out += "  (e error: absolute; t_c and peak overlap: relative; loss: dissipated fraction of the "
         "impact energy, absolute)\n";
  return out;
}

} // namespace

int check_command(const std::string& deck, const std::vector<std::string>& overrides,
                  const std::string& write_resolved) {
  const Comm comm;
  try {
    const Scene scene = read_deck(deck, overrides);
    if (comm.is_root()) {
      for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
      std::cout << derived_report(scene) << accuracy_section(scene) << "\n"
                << "deck OK: " << deck << "\n";
      if (!write_resolved.empty()) {
        if (const int code = write_resolved_deck(scene, write_resolved)) return code;
        std::cout << "resolved deck written: " << write_resolved << "\n";
      }
    }
    return 0;
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

} // namespace segdem

namespace segdem {

int keys_command(const std::string& table, bool markdown, bool list_tables) {
  const Comm comm;
  try {
    std::string text;
    if (list_tables)
      for (const std::string& id : deck_reference_tables()) text += id + "\n";
    else
      text = deck_reference(table, markdown);
    if (comm.is_root()) std::cout << text;
    return 0;
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

} // namespace segdem
