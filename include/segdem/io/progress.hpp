// The run's voice: the log header, the progress line at a fixed wall interval, and the
// end-of-run tables. Rank 0 prints; every rank takes part in the reductions.
#pragma once

#include "segdem/simulation.hpp"

#include <chrono>
#include <iosfwd>

namespace segdem {

class Progress {
public:
  Progress(const Simulation& sim, std::ostream& out, double interval_s);
  // Called every step on every rank; prints when the wall interval has passed (collective).
  void maybe_print(const Simulation& sim);
  void print_now(const Simulation& sim);
  double elapsed() const;
  double ns_per_particle_step() const; // core time (wall x ranks) per particle-step

private:
  std::ostream& out_;
  double interval_;
  std::chrono::steady_clock::time_point start_, last_;
  std::int64_t start_step_ = 0;
  double particle_steps_ = 0; // accumulated sum of particles over steps
  int lines_ = 0;
  int n_ranks_ = 1;
};

void print_header(const Simulation& sim, std::ostream& out);
void print_timing_table(const Simulation& sim, const Comm& comm, double wall, std::ostream& out);

} // namespace segdem
