// segdem-bench: the benchmark command. Runs a deck for a number of untimed steps (to fill or
// settle it), then times a number of steps and prints ns per particle-step, the phase profile,
// bytes per particle, contacts and halo sizes. Figures only; no pass/fail.
//
//   mpirun -n N segdem-bench DECK [--settle-steps S] [--steps M] [--set key=value ...]
#include "segdem/io/deck.hpp"
#include "segdem/simulation.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mpi.h>

using namespace segdem;

namespace {

void report(const Simulation& sim, const Comm& comm, const PhaseTimers& before, double wall,
            std::int64_t steps, const char* label) {
  const GlobalStats g = sim.stats();
  const std::int64_t ghosts = static_cast<std::int64_t>(sim.halo().ghosts_received());
  const std::int64_t ghosts_max = comm.max(ghosts), ghosts_sum = comm.sum(ghosts);
  const std::int64_t bytes = comm.sum(static_cast<std::int64_t>(sim.memory_bytes()));
  const double wall_max = comm.max(wall);
  const double n = static_cast<double>(g.particles);
  const double core_ns = wall_max * 1e9 * comm.size() / (n * static_cast<double>(steps));
  double phase[static_cast<int>(Phase::Count)];
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k) {
    const Phase p = static_cast<Phase>(k);
    phase[k] = comm.max(sim.timers().seconds(p) - before.seconds(p));
  }
  if (!comm.is_root()) return;
  std::printf("== %s: %lld particles, %d rank(s), %lld timed steps\n", label,
              static_cast<long long>(g.particles), comm.size(), static_cast<long long>(steps));
  std::printf("wall ns per particle-step      %10.1f\n", wall_max * 1e9 / (n * steps));
  std::printf("core ns per particle-step      %10.1f   (wall x ranks)\n", core_ns);
  std::printf("bytes per particle             %10.1f   (particles, lists, history, ghosts)\n",
              static_cast<double>(bytes) / n);
  std::printf("contacts per particle          %10.3f   (pairs %lld, walls %lld)\n",
              static_cast<double>(g.pair_contacts + g.wall_contacts) / n,
              static_cast<long long>(g.pair_contacts), static_cast<long long>(g.wall_contacts));
  std::printf("kinetic energy                 %10.3e J\n",
              g.kinetic_energy.empty() ? 0.0 : g.kinetic_energy[0] + g.kinetic_energy.back());
  std::printf("max overlap / d                %10.3f %%\n", 100 * g.max_overlap_ratio);
  std::printf("owned per rank max/min         %10lld / %lld\n", static_cast<long long>(g.local_max),
              static_cast<long long>(g.local_min));
  std::printf("halo ghosts per rank max/mean  %10lld / %.1f\n", static_cast<long long>(ghosts_max),
              static_cast<double>(ghosts_sum) / comm.size());
  std::printf("neighbour rebuilds so far      %10lld\n", static_cast<long long>(sim.rebuilds()));
  std::printf("phase profile (max over ranks, ns per particle-step):\n");
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k) {
    std::printf("  %-14s %10.1f\n", phase_name(static_cast<Phase>(k)),
                phase[k] * 1e9 / (n * static_cast<double>(steps)));
  }
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  CLI::App app{"segdem-bench: time a deck after filling or settling it"};
  std::string deck;
  std::vector<std::string> sets;
  std::int64_t settle = 0, steps = 1000;
  app.add_option("deck", deck, "deck file")->required();
  app.add_option("--settle-steps", settle, "untimed steps first (fill / settle)");
  app.add_option("--steps", steps, "timed steps");
  app.add_option("--set", sets, "deck override key=value (repeatable)");
  int code = 0;
  try {
    app.parse(argc, argv);
    const Comm comm;
    const Scene scene = read_deck(deck, sets);
    Simulation sim(scene, comm);
    if (sim.pack_shortfall() > 0 && comm.is_root())
      std::fprintf(stderr, "warning: the pack placed only %lld of %lld particles\n",
                   static_cast<long long>(scene.pack.count - sim.pack_shortfall()),
                   static_cast<long long>(scene.pack.count));
    const auto t0 = std::chrono::steady_clock::now();
    sim.run_steps(settle);
    const double settle_wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (settle > 0) report(sim, comm, PhaseTimers{}, settle_wall, settle, "settle/fill phase");
    const PhaseTimers before = sim.timers();
    const auto t1 = std::chrono::steady_clock::now();
    sim.run_steps(steps);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    report(sim, comm, before, wall, steps, "timed phase");
  } catch (const CLI::ParseError& e) {
    code = app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = 2;
  }
  MPI_Finalize();
  return code;
}
