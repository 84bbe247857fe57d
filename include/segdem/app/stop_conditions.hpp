// Why a run should stop early and checkpoint: SIGUSR1/SIGTERM, a STOP file in the output
// directory, or a wall-time budget about to run out. Signals reach ranks at different times,
// so the handler only sets a flag and the ranks agree at a step boundary.
#pragma once

#include "segdem/parallel/comm.hpp"

#include <chrono>
#include <string>

namespace segdem {

enum class StopReason { None, Signal, StopFile, Walltime };
const char* describe(StopReason r);

class StopConditions {
public:
  // walltime_s <= 0: no budget.
  StopConditions(std::string out_dir, double walltime_s);
  ~StopConditions();
  StopConditions(const StopConditions&) = delete;
  StopConditions& operator=(const StopConditions&) = delete;

  // Collective; cheap enough to call every few steps.
  StopReason poll(const Comm& comm);
  // The longest checkpoint write so far; the budget keeps room for one more.
  void note_checkpoint_seconds(double s);
  double elapsed() const;

private:
  std::string stop_file_;
  double budget_;
  double reserve_ = 0;
  std::chrono::steady_clock::time_point start_;
};

// Parses "3600", "90m", "1:30:00" or "2:00:00:00" (days) into seconds; throws on bad text.
double parse_walltime(const std::string& text);

} // namespace segdem
