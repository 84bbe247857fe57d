#include "segdem/io/progress.hpp"

#include "segdem/version.hpp"

#include <cstdio>
#include <ostream>
#include <string>

namespace segdem {

namespace {

// A few short events are usual when the stream lands on a heap near the inlet; more are news.
constexpr std::int64_t kFewShortEvents = 3;
// Owing up to two events' mass is a feed keeping up event by event; more is a backlog.
constexpr double kBehindEvents = 2;

std::string format_eta(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--:--";
  const long t = static_cast<long>(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

} // namespace

Progress::Progress(const Simulation& sim, std::ostream& out, double interval_s)
    : out_(out), interval_(interval_s), start_(std::chrono::steady_clock::now()), last_(start_),
      start_step_(sim.step_index()), n_ranks_(sim.comm().size()) {}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::ns_per_particle_step() const {
  return particle_steps_ > 0 ? elapsed() * 1e9 * n_ranks_ / particle_steps_ : 0.0;
}

void Progress::maybe_print(const Simulation& sim) {
  particle_steps_ += static_cast<double>(sim.particles_expected());
  if (sim.step_index() % 50 != 0) return;
  // Rank 0's clock decides, so all ranks enter the reductions together.
  int due = 0;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() >= interval_) due = 1;
  MPI_Bcast(&due, 1, MPI_INT, 0, sim.comm().raw());
  if (due) print_now(sim);
}

void Progress::print_now(const Simulation& sim) {
  last_ = std::chrono::steady_clock::now();
  const GlobalStats g = sim.stats();
  if (!sim.comm().is_root()) return;
  if (lines_ % 40 == 0) {
    out_ << "    step     time_s  particles   target  KE_J(per species)      ovl_max/d  "
            "contacts  imb  steps/s  ns/pstep       ETA\n";
  }
  ++lines_;
  const double wall = elapsed();
  const double steps = static_cast<double>(sim.step_index() - start_step_);
  const double rate = wall > 0 ? steps / wall : 0;
  const double remaining = static_cast<double>(sim.steps_total() - sim.step_index());
  const double imbalance = g.imbalance;
  std::string ke;
  for (double e : g.kinetic_energy) {
    char b[24];
    std::snprintf(b, sizeof b, "%s%.2e", ke.empty() ? "" : "/", e);
    ke += b;
  }
  const auto target = sim.scene().feed.enabled ? sim.scene().feed.target_count : g.particles;
  char line[256];
  std::snprintf(
      line, sizeof line, "%8lld %10.4f %10lld %8lld  %-22s %8.2f%% %9lld %4.2f %8.1f %9.1f  %s\n",
      static_cast<long long>(sim.step_index()), sim.time(), static_cast<long long>(g.particles),
      static_cast<long long>(target), ke.c_str(), 100.0 * g.max_overlap_ratio,
      static_cast<long long>(g.pair_contacts + g.wall_contacts), imbalance, rate,
      ns_per_particle_step(), format_eta(rate > 0 ? remaining / rate : -1).c_str());
  out_ << line;
  // A feed with short events says so while it runs (the same on every rank: each runs the feed),
  // and that it is falling behind once it owes more than kBehindEvents events' mass.
  const FeedState& f = sim.feed().state();
  if (f.shortfall_events > kFewShortEvents) {
    const FeedSpec& spec = sim.scene().feed;
    const double events_owed = sim.feed().owed_mass() / (spec.mass_rate * spec.interval);
    char feed[200];
    std::snprintf(feed, sizeof feed,
                  "         feed: %lld of %lld events short, %.3g kg owed (%.1f events' mass)%s\n",
                  static_cast<long long>(f.shortfall_events), static_cast<long long>(f.events),
                  sim.feed().owed_mass(), events_owed,
                  events_owed > kBehindEvents ? ": FALLING BEHIND (segdem check: feed column)"
                                              : "");
    out_ << feed;
  }
  out_ << std::flush;
}

void print_header(const Simulation& sim, std::ostream& out) {
  const Scene& s = sim.scene();
  const auto dims = sim.decomposition().grid().dims();
  out << "segdem " << kVersion << " (git " << kGitSha << ")\n"
      << "deck: " << s.source_path << "\n"
      << "ranks: " << sim.decomposition().n_ranks() << ", cells " << dims[0] << " x " << dims[1]
      << " x " << dims[2] << " (edge " << sim.decomposition().grid().cell_edge().x() << " m)\n"
      << "contact law: " << describe(s.contact) << "\n"
      << "dt = " << s.time.dt << " s = " << s.time.dt / sim.materials().min_rayleigh_time()
      << " t_R(min); " << sim.steps_total() << " steps\n"
      << "determinism: results are bitwise identical on any number of ranks (pairs in canonical "
         "id order, sums in partner-id order, no reduction feeds the dynamics)\n";
}

void print_timing_table(const Simulation& sim, const Comm& comm, double wall, std::ostream& out) {
  const PhaseTimers& t = sim.timers();
  if (comm.is_root()) {
    out << "\nphase           max_s    avg_s   %wall\n";
  }
  double accounted = 0;
  for (int k = 0; k < static_cast<int>(Phase::Count); ++k) {
    const double mine = t.seconds(static_cast<Phase>(k));
    const double mx = comm.max(mine), avg = comm.sum(mine) / comm.size();
    accounted += avg;
    if (comm.is_root()) {
      char line[128];
      std::snprintf(line, sizeof line, "%-12s %8.3f %8.3f %7.1f\n",
                    phase_name(static_cast<Phase>(k)), mx, avg,
                    wall > 0 ? 100.0 * avg / wall : 0.0);
      out << line;
    }
  }
  if (comm.is_root()) {
    char line[128];
    std::snprintf(line, sizeof line, "%-12s %8s %8.3f %7.1f\n", "other", "", wall - accounted,
                  wall > 0 ? 100.0 * (wall - accounted) / wall : 0.0);
    out << line;
  }
}

} // namespace segdem
