// law-trace DECK --steps N --out TRACE.csv [--every K]: the engine's state of every particle at
// step 0 and after every K-th step, one row per particle in id order, in the CSV layout of the
// independent Python reference (tests/reference/dem_reference.py), so that the two can be
// compared step by step. One rank; the deck's own duration is ignored (N steps are taken).
#include "segdem/io/deck.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/simulation.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <mpi.h>
#include <numeric>

using namespace segdem;

namespace {

void write_rows(std::FILE* out, const Simulation& sim) {
  const Particles& p = sim.particles();
  std::vector<std::size_t> order(p.n_owned);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  for (std::size_t i : order)
    std::fprintf(out, "%lld,%.17g,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                 static_cast<long long>(sim.step_index()), sim.time(),
                 static_cast<long long>(p.id[i]), p.x[i].x(), p.x[i].y(), p.x[i].z(), p.v[i].x(),
                 p.v[i].y(), p.v[i].z(), p.omega[i].x(), p.omega[i].y(), p.omega[i].z());
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int code = 0;
  {
    std::string deck, out_path;
    std::int64_t steps = 0, every = 1;
    CLI::App app{"Per-step trace of a deck's particles (compared with tests/reference)"};
    app.add_option("deck", deck)->required();
    app.add_option("--steps", steps)->required()->check(CLI::PositiveNumber);
    app.add_option("--out", out_path)->required();
    app.add_option("--every", every)->check(CLI::PositiveNumber);
    try {
      app.parse(argc, argv);
      Comm comm;
      if (comm.size() != 1) throw std::runtime_error("law-trace runs on one rank");
      Simulation sim(read_deck(deck), comm);
      std::FILE* out = std::fopen(out_path.c_str(), "w");
      if (!out) throw std::runtime_error("cannot write '" + out_path + "'");
      std::fprintf(out, "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz\n");
      write_rows(out, sim);
      for (std::int64_t k = 1; k <= steps; ++k) {
        sim.step();
        if (k % every == 0) write_rows(out, sim);
      }
      if (std::fclose(out) != 0) throw std::runtime_error("cannot write '" + out_path + "'");
    } catch (const CLI::ParseError& e) {
      code = app.exit(e);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 2;
    }
  }
  MPI_Finalize();
  return code;
}
