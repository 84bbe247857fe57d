// Per-phase wall-clock timers for the end-of-run table and the progress line.
#pragma once

#include <array>
#include <chrono>

namespace segdem {

// Neighbour = the rebuild decision; a rebuild is split into Migrate (history, loss checks,
// migration, sort), GhostBuild (new halo) and Lists (pair, wall and gather lists, history).
enum class Phase {
  Feed,
  Integrate,
  Neighbor,
  Migrate,
  GhostBuild,
  Lists,
  Halo,
  PairForces,
  WallForces,
  Gather,
  Output,
  Balance,
  Count
};

inline const char* phase_name(Phase p) {
  constexpr const char* names[] = {"feed",        "integrate", "rebuild?",     "migrate",
                                   "ghost build", "lists",     "halo refresh", "pair forces",
                                   "wall forces", "gather",    "output",       "balance"};
  return names[static_cast<int>(p)];
}

class PhaseTimers {
public:
  double seconds(Phase p) const { return total_[static_cast<int>(p)]; }
  void add(Phase p, double s) { total_[static_cast<int>(p)] += s; }

private:
  std::array<double, static_cast<int>(Phase::Count)> total_{};
};

// Adds the lifetime of the scope to one phase.
class ScopedPhase {
public:
  ScopedPhase(PhaseTimers& t, Phase p) : t_(t), p_(p), start_(std::chrono::steady_clock::now()) {}
  ~ScopedPhase() {
    t_.add(p_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

private:
  PhaseTimers& t_;
  Phase p_;
  std::chrono::steady_clock::time_point start_;
};

} // namespace segdem
