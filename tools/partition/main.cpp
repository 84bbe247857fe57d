// segdem-partition: how would a saved state split over N ranks? For each rank count, the static
// slabs the engine uses today, the Hilbert-curve split and METIS (unit edge weights, and edge
// weights from the particles per cell): work imbalance, halo size,
// neighbour ranks, edge cut and a predicted parallel efficiency (docs/scaling.md).
//
//   segdem-partition STATE.h5 [--deck DECK] [--ranks 8,16,32] [--json FILE] [model options]
//   segdem-partition DECK.toml ...        (the deck's [init] from names the state)
//
// Exit status: 0 success, 1 the --json file cannot be written, 2 bad input or arguments.
#include "evaluate.hpp"
#include "report.hpp"
#include "segdem/parallel/partition.hpp"
#include "state.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <fstream>
#include <iostream>

using namespace segdem;
using namespace segdem::partition_tool;

namespace {

// Defaults of the cost model (docs/scaling.md, "Cost model", has the runs and the arithmetic).
// Measured 2026-12-24 with segdem-bench on one core of the quiet 2-core VM: the stream scene
// (decks/bench-stream.toml, 30,514 particles, 2.06 touching pairs per particle) and the settled
// bed agree: pair forces + gather 39 ns per touching pair; integrate, rebuild check, lists, feed
// and wall forces 17-21 ns per particle. A ghost: the stream's 2-rank halo refresh, 23 ns per
// ghost received (waiting for the partner included). Estimated, not measured: a message costs
// a typical MPI latency; a cell costs its share of the cell-list rebuild.
constexpr double kCellNs = 0.05;
constexpr double kParticleNs = 20.0;
constexpr double kContactNs = 39.0;
constexpr double kGhostNs = 20.0;
constexpr double kMessageNs = 2000.0;

struct Options {
  std::string input, deck, json;
  std::vector<int> ranks{8, 16, 32, 64, 128, 256};
  double ubvec = 1.03;
  MetisOptions metis;
  CostModel cost;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<MapFigures> evaluate_ranks(const LoadedState& s, const CellCounts& counts,
                                       const std::vector<double>& work, int n, const Options& o) {
  std::vector<MapFigures> rows;
  auto add = [&](const char* method, const std::vector<int>& owner, double secs, std::string note) {
    MapFigures f = evaluate_map(s.grid, owner, n, counts, work, o.cost);
    f.method = method;
    f.seconds = secs;
    f.note = std::move(note);
    rows.push_back(std::move(f));
  };
  auto t0 = std::chrono::steady_clock::now();
  const Decomposition slabs = Decomposition::horizontal_slabs(s.grid, n);
  add("static", slabs.owners(), seconds_since(t0), "");
  t0 = std::chrono::steady_clock::now();
  const std::vector<int> sfc = sfc_partition(s.grid, work, n);
  add("sfc", sfc, seconds_since(t0), "");
  // METIS with unit edge weights (cut cell pairs), and with edge weights from the particles
  // per cell (cut halo traffic): the second aims at the ghosts themselves.
  for (const bool halo : {false, true}) {
    t0 = std::chrono::steady_clock::now();
    const MetisResult m =
        metis_partition(s.grid, work, halo ? &counts.particles : nullptr, n, o.ubvec, o.metis);
    const double metis_s = seconds_since(t0);
    const char* name = halo ? "metis-halo" : "metis";
    if (m.ok) {
      add(name, m.owner, metis_s, m.note);
      continue;
    }
    MapFigures f;
    f.method = name;
    f.ranks = n;
    f.ok = false;
    f.note = m.note;
    rows.push_back(std::move(f));
  }
  return rows;
}

} // namespace

int main(int argc, char** argv) {
  Options o;
  o.cost.work = {kCellNs, kParticleNs, kContactNs};
  o.cost.ghost_ns = kGhostNs;
  o.cost.message_ns = kMessageNs;
  CLI::App app{"Compare cell -> rank partitions (static slabs, Hilbert curve, METIS) of a saved "
               "segdem state at several rank counts: work imbalance, halo, neighbour ranks and "
               "predicted parallel efficiency.",
               "segdem-partition"};
  app.add_option("INPUT", o.input,
                 "a state (final.h5, snap_NNNNNN.h5, checkpoint_?.h5), or a deck whose [init] "
                 "from names one")
      ->required();
  app.add_option("--deck", o.deck, "deck for the state (default: the deck the state stores)");
  app.add_option("--ranks", o.ranks, "rank counts, comma separated")
      ->delimiter(',')
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--json", o.json, "also write the figures to this file as JSON");
  app.add_option("--ubvec", o.ubvec, "METIS load tolerance (max/mean)")->capture_default_str();
  app.add_option("--seed", o.metis.seed, "METIS seed")->capture_default_str();
  app.add_option("--ncuts", o.metis.ncuts, "METIS partitionings tried (best kept)")
      ->capture_default_str();
  app.add_option("--cell-ns", o.cost.work.cell_ns, "work per cell per step, ns")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--particle-ns", o.cost.work.particle_ns, "work per particle per step, ns")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--contact-ns", o.cost.work.contact_ns, "work per touching pair per step, ns")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--ghost-ns", o.cost.ghost_ns, "cost per ghost received per step, ns")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--message-ns", o.cost.message_ns, "cost per neighbour rank per step, ns")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "segdem-partition: error: " << e.what() << "\n"
              << "run 'segdem-partition --help' for usage\n";
    return 2;
  }

  Report report;
  LoadedState state;
  CellCounts counts;
  try {
    state = load_state(o.input, o.deck);
    counts = count_cells(state.grid, state.x, state.radius);
    const std::vector<double> work = cell_work(counts, o.cost.work);
    report.state = &state;
    report.counts = &counts;
    report.cost = o.cost;
    report.ubvec = o.ubvec;
    report.metis = o.metis;
    for (int n : o.ranks) {
      const auto t0 = std::chrono::steady_clock::now();
      for (MapFigures& f : evaluate_ranks(state, counts, work, n, o))
        report.rows.push_back(std::move(f));
      std::cerr << "segdem-partition: " << n << " ranks done in " << seconds_since(t0)
                << " s\n"; // METIS can take minutes on large, mostly empty grids
    }
  } catch (const std::exception& e) {
    std::cerr << "segdem-partition: error: " << e.what() << "\n";
    return 2;
  }
  print_table(std::cout, report);
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    write_json(out, report);
    out.close();
    if (!out) {
      std::cerr << "segdem-partition: error: cannot write --json file '" << o.json << "'\n";
      return 1;
    }
  }
  return 0;
}
