#include "segdem/app/balance_log.hpp"

#include "segdem/parallel/partition.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace segdem {

std::string describe(const RebalanceEvent& e) {
  char line[512];
  if (e.applied) {
    std::snprintf(line, sizeof line,
                  "rebalance: step %lld (%s): imbalance %.3f -> %.3f, %lld cells moved, %lld "
                  "particles migrated, edge cut %lld, %.4f s (graph %.4f, partition %.4f, "
                  "migration %.4f)",
                  static_cast<long long>(e.step), e.method.c_str(), e.imbalance_before,
                  e.imbalance_after, static_cast<long long>(e.cells_moved),
                  static_cast<long long>(e.particles_migrated), static_cast<long long>(e.edge_cut),
                  e.seconds_graph + e.seconds_partition + e.seconds_migrate, e.seconds_graph,
                  e.seconds_partition, e.seconds_migrate);
  } else {
    std::snprintf(
        line, sizeof line, "balance: step %lld (%s): imbalance %.3f, a new map would give %.3f: ",
        static_cast<long long>(e.step), e.method.c_str(), e.imbalance_before, e.imbalance_after);
  }
  return e.applied ? std::string(line) : std::string(line) + e.note;
}

BalanceLog::BalanceLog(const Simulation& sim, const std::string& dir)
    : csv_path_((std::filesystem::path(dir) / "balance.csv").string()),
      events_path_((std::filesystem::path(dir) / "rebalance.csv").string()) {
  if (!sim.comm().is_root()) return;
  const bool fresh = !std::filesystem::exists(csv_path_);
  std::ofstream csv(csv_path_, std::ios::app);
  if (fresh) {
    csv << "# modelled work per rank, ns per step: " << sim.balancer().model().per_cell
        << " per cell + " << sim.balancer().model().per_particle << " per particle + "
        << sim.balancer().model().per_contact << " per contact end\nstep,imbalance,rank,work_ns\n";
  }
}

void BalanceLog::print_start(const Simulation& sim, std::ostream& out) const {
  const BalanceSpec& b = sim.balancer().spec();
  const WorkModel& m = sim.balancer().model();
  out << "balance: " << partition_method_name(b.method);
  if (b.method != BalanceMethod::Static)
    out << ", repartition above imbalance " << b.threshold << " (checked every " << b.check_every
        << " steps, at most every " << b.min_interval << ")";
  out << "; work per cell and step = " << m.per_cell << " ns + " << m.per_particle
      << " ns per particle + " << m.per_contact
      << " ns per contact end (from segdem-bench phase timings); history in " << csv_path_ << "\n";
}

void BalanceLog::after_step(const Simulation& sim, std::ostream& out) {
  const auto& events = sim.rebalance_events();
  const bool measured = sim.balance_checks() > checks_done_; // at most one check per step
  if (!measured && events.size() == events_done_) return;
  if (measured) {
    checks_done_ = sim.balance_checks();
    imbalance_sum_ += sim.last_balance_sample().imbalance;
    ++imbalance_count_;
  }
  if (sim.comm().is_root()) {
    const BalanceSample& s = sim.last_balance_sample();
    std::ofstream csv(csv_path_, std::ios::app);
    for (std::size_t r = 0; measured && r < s.rank_work.size(); ++r) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%lld,%.6f,%zu,%.1f\n", static_cast<long long>(s.step),
                    s.imbalance, r, s.rank_work[r]);
      csv << buf;
    }
    for (std::size_t k = events_done_; k < events.size(); ++k) {
      const RebalanceEvent& e = events[k];
      out << describe(e) << "\n";
      if (!e.applied) continue;
      const bool fresh = !std::filesystem::exists(events_path_);
      std::ofstream ev(events_path_, std::ios::app);
      if (fresh)
        ev << "step,method,imbalance_before,imbalance_after,cells_moved,particles_migrated,"
              "edge_cut,seconds_graph,seconds_partition,seconds_migrate\n";
      char buf[256];
      std::snprintf(buf, sizeof buf, "%lld,%s,%.6f,%.6f,%lld,%lld,%lld,%.6f,%.6f,%.6f\n",
                    static_cast<long long>(e.step), e.method.c_str(), e.imbalance_before,
                    e.imbalance_after, static_cast<long long>(e.cells_moved),
                    static_cast<long long>(e.particles_migrated),
                    static_cast<long long>(e.edge_cut), e.seconds_graph, e.seconds_partition,
                    e.seconds_migrate);
      ev << buf;
    }
  }
  events_done_ = events.size();
}

void BalanceLog::print_summary(const Simulation& sim, double wall_seconds,
                               std::ostream& out) const {
  if (!sim.comm().is_root()) return;
  int applied = 0;
  double seconds = 0;
  for (const RebalanceEvent& e : sim.rebalance_events()) {
    if (!e.applied) continue;
    ++applied;
    seconds += e.seconds_graph + e.seconds_partition + e.seconds_migrate;
  }
  const double mean_imbalance =
      imbalance_count_ > 0 ? imbalance_sum_ / static_cast<double>(imbalance_count_) : 1.0;
  char line[256];
  std::snprintf(line, sizeof line,
                "balance: %d rebalance(s), %.3f s (%.2f %% of the run); mean imbalance %.3f "
                "over %zu checks\n",
                applied, seconds, wall_seconds > 0 ? 100 * seconds / wall_seconds : 0.0,
                mean_imbalance, static_cast<std::size_t>(imbalance_count_));
  out << line;
}

} // namespace segdem
