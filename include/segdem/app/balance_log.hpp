// What the balancer did, for the user: one `rebalance:` line per applied repartition (and a
// `balance:` line for one that was computed and kept back), the per-rank work history appended
// to RUN/balance.csv, the repartitions to RUN/rebalance.csv, and the end-of-run summary. Rank 0
// writes; the others only keep count.
#pragma once

#include "segdem/simulation.hpp"

#include <cstddef>
#include <ostream>
#include <string>

namespace segdem {

class BalanceLog {
public:
  // The CSV is appended to (a resumed run adds its rows after the earlier ones; a step that
  // was redone after a restart appears twice, and the later row is the one of the finished run).
  BalanceLog(const Simulation& sim, const std::string& dir);
  void print_start(const Simulation& sim, std::ostream& out) const; // method, threshold, model
  void after_step(const Simulation& sim, std::ostream& out);
  void print_summary(const Simulation& sim, double wall_seconds, std::ostream& out) const;

private:
  std::string csv_path_;    // every measurement
  std::string events_path_; // every applied repartition
  std::int64_t checks_done_ = 0, imbalance_count_ = 0;
  double imbalance_sum_ = 0; // for the summary's time-averaged imbalance
  std::size_t events_done_ = 0;
};

std::string describe(const RebalanceEvent& e);

} // namespace segdem
