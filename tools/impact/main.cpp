// segdem-impact: per-contact errors of a deck's law against the time step (Table A of
// docs/accuracy-vs-cost.md). For each dt / t_R(min) given, every contact type of the deck is hit
// head-on and at 45 degrees at the deck's impact speed, at several contact phases, through the
// engine; the errors are against a converged step (app/impact_probe.hpp).
#include "segdem/app/impact_probe.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/json.hpp"
#include "segdem/materials.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mpi.h>
#include <sstream>

using namespace segdem;

namespace {

std::string json(const ContactError& r) {
  std::ostringstream o;
  o << "{\"contact\": " << json_string(r.label)
    << ", \"separated\": " << (r.separated ? "true" : "false")
    << ", \"restitution\": " << json_number(r.restitution)
    << ", \"contact_time_s\": " << json_number(r.contact_time)
    << ", \"peak_overlap_m\": " << json_number(r.peak_overlap)
    << ", \"oblique_energy_loss\": " << json_number(r.energy_loss)
    << ", \"steps_per_contact\": " << json_number(r.steps_per_contact)
    << ", \"e_error_mean\": " << json_number(r.e_mean)
    << ", \"e_error_worst\": " << json_number(r.e_worst)
    << ", \"tc_error_mean\": " << json_number(r.tc_mean)
    << ", \"tc_error_worst\": " << json_number(r.tc_worst)
    << ", \"overlap_error_mean\": " << json_number(r.overlap_mean)
    << ", \"overlap_error_worst\": " << json_number(r.overlap_worst)
    << ", \"loss_error_mean\": " << json_number(r.loss_mean)
    << ", \"loss_error_worst\": " << json_number(r.loss_worst) << "}";
  return o.str();
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  CLI::App app{"segdem-impact: per-contact errors of a deck's contact law against dt"};
  std::string deck, json_path;
  std::vector<std::string> sets;
  std::vector<double> ratios;
  double speed = 0;
  int phases = 4;
  app.add_option("deck", deck, "deck file")->required();
  app.add_option("--set", sets, "deck override key=value (repeatable)");
  app.add_option("--dt-ratio", ratios, "dt / t_R(min) values (default: the deck's dt)")
      ->delimiter(',')
      ->check(CLI::Range(1e-4, 1.0));
  app.add_option("--speed", speed, "impact speed, m/s (default: the deck's estimate)")
      ->check(CLI::PositiveNumber);
  app.add_option("--phases", phases, "contact phases per impact")->check(CLI::Range(1, 64));
  app.add_option("--json", json_path, "write the errors to this file as JSON");
  int code = 0;
  try {
    app.parse(argc, argv);
    const Scene scene = read_deck(deck, sets);
    const double t_r = MaterialTable(scene).min_rayleigh_time();
    if (ratios.empty()) ratios.push_back(scene.time.dt / t_r);
    ErrorOptions o;
    o.speed = speed > 0 ? speed : expected_impact_speed(scene);
    o.phases = phases;
    std::ostringstream js;
    js << "{\"deck\": " << json_string(deck) << ", \"speed_m_per_s\": " << json_number(o.speed)
       << ", \"t_r_min_s\": " << json_number(t_r) << ", \"phases\": " << phases
       << ", \"converged_dt_over_t_r\": " << json_number(o.converged_fraction) << ", \"rows\": [";
    std::printf("impact speed %.4g m/s, %d contact phases, errors against dt = t_R(min) x %.4g\n",
                o.speed, phases, o.converged_fraction);
    for (std::size_t k = 0; k < ratios.size(); ++k) {
      const double dt = ratios[k] * t_r;
      const std::vector<ContactError> rows = contact_errors(scene, dt, o);
      js << (k ? ", " : "") << "{\"dt_over_t_r\": " << json_number(ratios[k])
         << ", \"dt_s\": " << json_number(dt) << ", \"contacts\": [";
      std::printf("dt = %.4g t_R(min) = %.4g s\n", ratios[k], dt);
      for (std::size_t j = 0; j < rows.size(); ++j) {
        const ContactError& r = rows[j];
        js << (j ? ", " : "") << json(r);
        if (!r.separated)
          std::printf("  %-14s an impact did not end within 20 Hertz contact times: nothing "
                      "measured (null in the JSON)\n",
                      r.label.c_str());
        else if (r.finer_than_reference)
          std::printf("  %-14s e %.5f  steps %6.1f  dt is at or below the converged step: no "
                      "errors measured\n",
                      r.label.c_str(), r.restitution, r.steps_per_contact);
        else
          std::printf("  %-14s e %.5f  steps %6.1f  e err %+.2e (worst %+.2e)  t_c err %+.2e  "
                      "overlap err %+.2e  loss err %+.2e\n",
                      r.label.c_str(), r.restitution, r.steps_per_contact, r.e_mean, r.e_worst,
                      r.tc_mean, r.overlap_mean, r.loss_mean);
      }
      js << "]}";
    }
    js << "]}\n";
    if (!json_path.empty()) {
      std::ofstream out(json_path);
      out << js.str();
      if (!out) throw std::runtime_error("cannot write --json file '" + json_path + "'");
    }
  } catch (const CLI::ParseError& e) {
    code = app.exit(e);
  } catch (const DeckError& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = 1;
  }
  MPI_Finalize();
  return code;
}
