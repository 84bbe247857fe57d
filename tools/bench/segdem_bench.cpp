// segdem-bench: the benchmark command. Runs a deck for a number of untimed steps (to fill or
// settle it), then times a number of steps and prints ns per particle-step, the phase profile,
// rebuilds per 1000 steps and their cost in force passes, bytes per particle, contacts and halo
// sizes; --json writes the same figures machine-readably. Figures only; no pass/fail.
//
//   mpirun -n N segdem-bench DECK [--settle-steps S] [--steps M] [--set key=value ...]
//                                 [--json FILE]
#include "segdem/app/allocator.hpp"
#include "segdem/app/cli_errors.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/json.hpp"
#include "segdem/simulation.hpp"
#include "segdem/version.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mpi.h>
#include <sstream>

using namespace segdem;

namespace {

constexpr std::int64_t kMaxSteps = 1'000'000'000'000; // far beyond any benchmark

// The figures of one measured window (settle/fill or timed), as printed and as JSON.
struct Figures {
  std::string label;
  bool timed = true; // false for the settle/fill window, whose counts are its last step's
  std::int64_t particles = 0, steps = 0, rebuilds = 0, relists = 0; // full, movers only
  std::int64_t handovers = 0; // particles that changed owner at re-listings (all ranks)
  int ranks = 1;
  double wall_s = 0, wall_ns = 0, core_ns = 0, bytes_per_particle = 0;
  double rebuilds_per_1000 = 0;         // both kinds
  double rebuild_cost_force_passes = 0; // (migrate+ghost build+lists)/update over force pass
  std::int64_t pair_contacts = 0, wall_contacts = 0;
  double kinetic_energy = 0, max_overlap_ratio = 0;
  std::int64_t owned_max = 0, owned_min = 0, ghosts_max = 0;
  double ghosts_mean = 0;
  double phase_ns[static_cast<int>(Phase::Count)] = {};
  // Each rank's own profile and counts (--per-rank): where a 2-rank run waits for the other.
  struct RankFigures {
    double phase_ns[static_cast<int>(Phase::Count)] = {};
    std::int64_t owned = 0, ghosts = 0, touching_pairs = 0, candidate_pairs = 0;
  };
  std::vector<RankFigures> per_rank;
  // The balancer's work model fitted to this profile (balancer.hpp): ns per particle-step of
  // the per-particle phases, ns per contact end of the contact phases.
  double model_particle_ns = 0, model_contact_ns = 0;
};

double seconds(const double* phase, std::initializer_list<Phase> ps) {
  double s = 0;
  for (Phase p : ps) s += phase[static_cast<int>(p)];
  return s;
}

Figures measure(const Simulation& sim, const Comm& comm, const PhaseTimers& before,
                std::int64_t rebuilds_before, std::int64_t relists_before,
                std::int64_t handovers_before, double wall, std::int64_t steps, const char* label) {
  Figures f;
  f.label = label;
  const GlobalStats g = sim.stats();
  const std::int64_t ghosts = static_cast<std::int64_t>(sim.halo().ghosts_received());
  f.ghosts_max = comm.max(ghosts);
  f.ghosts_mean = static_cast<double>(comm.sum(ghosts)) / comm.size();
  const std::int64_t bytes = comm.sum(static_cast<std::int64_t>(sim.memory_bytes()));
  const double wall_max = comm.max(wall);
  f.particles = g.particles;
  f.ranks = comm.size();
  f.steps = steps;
  f.wall_s = wall_max;
  const double n = std::max<double>(1.0, static_cast<double>(g.particles));
  const double ps = n * static_cast<double>(std::max<std::int64_t>(steps, 1));
  f.wall_ns = wall_max * 1e9 / ps;
  f.core_ns = f.wall_ns * comm.size();
  f.bytes_per_particle = static_cast<double>(bytes) / n;
  f.pair_contacts = g.pair_contacts;
  f.wall_contacts = g.wall_contacts;
  for (double ke : g.kinetic_energy) f.kinetic_energy += ke;
  f.max_overlap_ratio = g.max_overlap_ratio;
  f.owned_max = g.local_max;
  f.owned_min = g.local_min;
  double phase[static_cast<int>(Phase::Count)];
  Figures::RankFigures mine;
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k) {
    const Phase p = static_cast<Phase>(k);
    const double s = sim.timers().seconds(p) - before.seconds(p);
    mine.phase_ns[k] = s * 1e9 / ps;
    phase[k] = comm.max(s);
    f.phase_ns[k] = phase[k] * 1e9 / ps;
  }
  mine.owned = static_cast<std::int64_t>(sim.particles().n_owned);
  mine.ghosts = ghosts;
  mine.touching_pairs = static_cast<std::int64_t>(sim.touching_pairs_here());
  mine.candidate_pairs = static_cast<std::int64_t>(sim.candidate_pairs_here());
  f.per_rank = comm.all_gather(mine);
  f.rebuilds = sim.rebuilds() - rebuilds_before;
  f.relists = sim.relists() - relists_before;
  f.handovers = comm.sum(sim.handovers_at_relists()) - handovers_before;
  const std::int64_t updates = f.rebuilds + f.relists;
  f.rebuilds_per_1000 = steps > 0 ? 1000.0 * static_cast<double>(updates) / steps : 0.0;
  const double rebuild_s = seconds(phase, {Phase::Migrate, Phase::GhostBuild, Phase::Lists});
  const double force_s = seconds(phase, {Phase::PairForces, Phase::WallForces, Phase::Gather});
  const double contact_ends = static_cast<double>(2 * g.pair_contacts + g.wall_contacts) / n;
  f.model_particle_ns = seconds(phase, {Phase::Feed, Phase::Integrate, Phase::Neighbor,
                                        Phase::Migrate, Phase::GhostBuild, Phase::Lists}) *
                        1e9 / ps;
  if (contact_ends > 0) f.model_contact_ns = force_s * 1e9 / ps / contact_ends;
  if (updates > 0 && force_s > 0)
    f.rebuild_cost_force_passes = (rebuild_s / static_cast<double>(updates)) /
                                  (force_s / static_cast<double>(std::max<std::int64_t>(steps, 1)));
  return f;
}

void print(const Figures& f) {
  std::printf("== %s: %lld particles, %d rank(s), %lld timed steps\n", f.label.c_str(),
              static_cast<long long>(f.particles), f.ranks, static_cast<long long>(f.steps));
  std::printf("wall ns per particle-step      %10.1f\n", f.wall_ns);
  std::printf("core ns per particle-step      %10.1f   (wall x ranks)\n", f.core_ns);
  std::printf("bytes per particle             %10.1f   (particles, lists, history, ghosts)\n",
              f.bytes_per_particle);
  const double n = std::max<double>(1.0, static_cast<double>(f.particles));
  std::printf("contacts per particle          %10.3f   (pairs %lld, walls %lld)\n",
              static_cast<double>(f.pair_contacts + f.wall_contacts) / n,
              static_cast<long long>(f.pair_contacts), static_cast<long long>(f.wall_contacts));
  std::printf("kinetic energy                 %10.3e J\n", f.kinetic_energy);
  std::printf("max overlap / d                %10.3f %%\n", 100 * f.max_overlap_ratio);
  std::printf("owned per rank max/min         %10lld / %lld\n", static_cast<long long>(f.owned_max),
              static_cast<long long>(f.owned_min));
  std::printf("halo ghosts per rank max/mean  %10lld / %.1f\n",
              static_cast<long long>(f.ghosts_max), f.ghosts_mean);
  std::printf("neighbour rebuilds             %10lld   (%.2f per 1000 steps: %lld full, %lld "
              "re-listings of the movers, which handed %lld particles to another rank)\n",
              static_cast<long long>(f.rebuilds + f.relists), f.rebuilds_per_1000,
              static_cast<long long>(f.rebuilds), static_cast<long long>(f.relists),
              static_cast<long long>(f.handovers));
  std::printf("rebuild cost                   %10.2f   force passes per rebuild "
              "((migrate+ghost build+lists) / (pair+wall+gather))\n",
              f.rebuild_cost_force_passes);
  if (f.timed) // the settle/fill window's particle and contact counts are its last step's
    std::printf("work model                     %10.1f   ns per particle + %.1f ns per contact "
                "end (the balancer's b and c fitted to this profile; 1 rank is the "
                "calibration)\n",
                f.model_particle_ns, f.model_contact_ns);
  std::printf("phase profile (max over ranks, ns per particle-step):\n");
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k)
    std::printf("  %-14s %10.1f\n", phase_name(static_cast<Phase>(k)), f.phase_ns[k]);
}

// Each rank's profile side by side (ns per particle-step of the whole run, so the columns of a
// balanced run are equal and each is about 1/N of the 1-rank figure).
void print_per_rank(const Figures& f) {
  std::printf("per rank (ns per particle-step of the whole run):\n  %-14s", "rank");
  for (std::size_t r = 0; r < f.per_rank.size(); ++r) std::printf(" %8zu", r);
  std::printf("\n");
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k) {
    std::printf("  %-14s", phase_name(static_cast<Phase>(k)));
    for (const auto& r : f.per_rank) std::printf(" %8.2f", r.phase_ns[k]);
    std::printf("\n");
  }
  const auto row = [&](const char* name, auto get) {
    std::printf("  %-14s", name);
    for (const auto& r : f.per_rank) std::printf(" %8lld", static_cast<long long>(get(r)));
    std::printf("\n");
  };
  row("owned", [](const Figures::RankFigures& r) { return r.owned; });
  row("ghosts", [](const Figures::RankFigures& r) { return r.ghosts; });
  row("touching pairs", [](const Figures::RankFigures& r) { return r.touching_pairs; });
  row("candidates", [](const Figures::RankFigures& r) { return r.candidate_pairs; });
}

std::string json(const Figures& f) {
  std::ostringstream o;
  o << "{\"label\": " << json_string(f.label) << ", \"particles\": " << f.particles
    << ", \"ranks\": " << f.ranks << ", \"steps\": " << f.steps
    << ", \"wall_seconds\": " << json_number(f.wall_s)
    << ", \"ns_per_particle_step_wall\": " << json_number(f.wall_ns)
    << ", \"ns_per_particle_step_core\": " << json_number(f.core_ns)
    << ", \"rebuilds\": " << f.rebuilds + f.relists << ", \"full_rebuilds\": " << f.rebuilds
    << ", \"relists\": " << f.relists << ", \"handovers\": " << f.handovers
    << ", \"rebuilds_per_1000_steps\": " << json_number(f.rebuilds_per_1000)
    << ", \"rebuild_cost_force_passes\": " << json_number(f.rebuild_cost_force_passes)
    << ", \"bytes_per_particle\": " << json_number(f.bytes_per_particle)
    << ", \"work_model_particle_ns\": " << json_number(f.model_particle_ns)
    << ", \"work_model_contact_end_ns\": " << json_number(f.model_contact_ns)
    << ", \"pair_contacts\": " << f.pair_contacts << ", \"wall_contacts\": " << f.wall_contacts
    << ", \"contacts_per_particle\": "
    << json_number(static_cast<double>(f.pair_contacts + f.wall_contacts) /
                   std::max<double>(1.0, static_cast<double>(f.particles)))
    << ", \"kinetic_energy_J\": " << json_number(f.kinetic_energy)
    << ", \"max_overlap_ratio\": " << json_number(f.max_overlap_ratio)
    << ", \"owned_per_rank_max\": " << f.owned_max << ", \"owned_per_rank_min\": " << f.owned_min
    << ", \"ghosts_per_rank_max\": " << f.ghosts_max
    << ", \"ghosts_per_rank_mean\": " << json_number(f.ghosts_mean)
    << ", \"phase_ns_per_particle_step\": {";
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k)
    o << (k ? ", " : "") << json_string(phase_name(static_cast<Phase>(k))) << ": "
      << json_number(f.phase_ns[k]);
  o << "}}";
  return o.str();
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  segdem::keep_freed_memory(); // after MPI_Init, which may set the heap's thresholds itself
  CLI::App app{"segdem-bench: time a deck after filling or settling it"};
  app.set_version_flag("--version",
                       std::string(segdem::kVersion) + " (git " + segdem::kGitSha + ")");
  std::string deck, json_path;
  std::vector<std::string> sets;
  std::int64_t settle = 0, steps = 1000;
  app.add_option("deck", deck, "deck file")->required();
  app.add_option("--settle-steps", settle, "untimed steps first (fill / settle)")
      ->check(CLI::Range(std::int64_t{0}, kMaxSteps));
  app.add_option("--steps", steps, "timed steps")->check(CLI::Range(std::int64_t{1}, kMaxSteps));
  app.add_option("--set", sets, "deck override key=value (repeatable)");
  app.add_option("--json", json_path, "also write the figures to this file as JSON");
  bool full_rebuilds = false;
  app.add_flag("--full-rebuilds", full_rebuilds,
               "never re-list only the movers: every list update is a full rebuild (bitwise the "
               "same results; for comparing the cost)");
  bool refresh_all = false;
  app.add_flag("--refresh-all", refresh_all,
               "refresh every ghost every step, not only those a candidate pair reads (bitwise "
               "the same results; for comparing the cost)");
  std::string kernel = "auto";
  app.add_option("--pair-kernel", kernel,
                 "pair pass: auto (SIMD where the CPU allows), simd or scalar; all give bitwise "
                 "the same results")
      ->check(CLI::IsMember({"auto", "simd", "scalar"}));
  bool per_rank = false;
  app.add_flag("--per-rank", per_rank,
               "also print each rank's phase profile, owned particles, ghosts and touching pairs "
               "(pairs with a ghost counted on both ranks)");
  int code = 0;
  {
    const Comm comm;
    try {
      app.parse(argc, argv);
      const Scene scene = read_deck(deck, sets);
      Simulation sim(scene, comm);
      select_pair_kernel(sim, kernel, comm.is_root());
      sim.set_relisting(!full_rebuilds);
      sim.set_listed_refresh(!refresh_all);
      if (sim.pack_shortfall() > 0 && comm.is_root())
        std::fprintf(stderr, "warning: the pack placed only %lld of %lld particles\n",
                     static_cast<long long>(scene.pack.count - sim.pack_shortfall()),
                     static_cast<long long>(scene.pack.count));
      const auto t0 = std::chrono::steady_clock::now();
      sim.run_steps(settle);
      const double settle_wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::vector<Figures> windows;
      if (settle > 0) {
        windows.push_back(
            measure(sim, comm, PhaseTimers{}, 0, 0, 0, settle_wall, settle, "settle/fill phase"));
        windows.back().timed = false;
      }
      const PhaseTimers before = sim.timers();
      const std::int64_t rebuilds_before = sim.rebuilds(), relists_before = sim.relists();
      const std::int64_t handovers_before = comm.sum(sim.handovers_at_relists());
      const auto t1 = std::chrono::steady_clock::now();
      sim.run_steps(steps);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      windows.push_back(measure(sim, comm, before, rebuilds_before, relists_before,
                                handovers_before, wall, steps, "timed phase"));
      if (comm.is_root()) {
        for (const Figures& f : windows) {
          print(f);
          if (per_rank) print_per_rank(f);
        }
        if (!json_path.empty()) {
          std::ofstream out(json_path);
          out << "{\"deck\": " << json_string(deck) << ", \"scene\": " << json_string(scene.name)
              << ", \"ranks\": " << comm.size()
              << ", \"pair_kernel\": " << json_string(pair_kernel_name(sim.pair_kernel()))
              << ", \"settle_steps\": " << settle << ", \"timed\": " << json(windows.back());
          if (windows.size() > 1) out << ", \"settle\": " << json(windows.front());
          out << "}\n";
          if (!out) throw std::runtime_error("cannot write --json file '" + json_path + "'");
        }
      }
    } catch (const CLI::ParseError& e) {
      code = comm.is_root() ? segdem::command_line_exit(app, e) : (e.get_exit_code() == 0 ? 0 : 2);
    } catch (const DeckError& e) {
      if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
      code = 2;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 2;
    }
  } // Comm ends before MPI does
  MPI_Finalize();
  return code;
}
