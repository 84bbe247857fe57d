#include "segdem/app/stop_conditions.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace segdem {

namespace {
volatile std::sig_atomic_t g_signalled = 0;
// The first signal asks for a checkpoint at the next step boundary; a second one, while that
// is still pending (a long step, a long write), is not asked twice: it ends the process at once.
extern "C" void on_stop_signal(int sig) {
  if (g_signalled) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signalled = 1;
}
} // namespace

const char* describe(StopReason r) {
  switch (r) {
  case StopReason::Signal:
    return "a stop signal (SIGUSR1/SIGTERM)";
  case StopReason::StopFile:
    return "a STOP file in the output directory";
  case StopReason::Walltime:
    return "the --walltime budget";
  default:
    return "nothing";
  }
}

StopConditions::StopConditions(std::string out_dir, double walltime_s)
    : stop_file_((std::filesystem::path(out_dir) / "STOP").string()), budget_(walltime_s),
      start_(std::chrono::steady_clock::now()) {
  g_signalled = 0;
  std::signal(SIGUSR1, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

StopConditions::~StopConditions() {
  std::signal(SIGUSR1, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

double StopConditions::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void StopConditions::note_checkpoint_seconds(double s) {
  reserve_ = std::max(reserve_, s);
}

StopReason StopConditions::poll(const Comm& comm) {
  int code = g_signalled ? 1 : 0;
  if (comm.is_root() && code == 0) {
    std::error_code ec;
    if (std::filesystem::exists(stop_file_, ec)) code = 2;
    // Keep room for two checkpoint writes plus 5 % of the budget (at most a minute).
    else if (budget_ > 0 && elapsed() >= budget_ - 2 * reserve_ - std::min(60.0, 0.05 * budget_))
      code = 3;
  }
  int agreed = 0;
  MPI_Allreduce(&code, &agreed, 1, MPI_INT, MPI_MAX, comm.raw());
  return agreed == 1   ? StopReason::Signal
         : agreed == 2 ? StopReason::StopFile
         : agreed == 3 ? StopReason::Walltime
                       : StopReason::None;
}

double parse_walltime(const std::string& text) {
  const auto bad = [&] {
    return std::invalid_argument("--walltime '" + text +
                                 "': expected seconds (3600), minutes (90m) or [[D:]H:]M:S");
  };
  if (text.empty()) throw bad();
  try {
    if (text.back() == 'm' || text.back() == 's' || text.back() == 'h') {
      std::size_t used = 0;
      const double v = std::stod(text.substr(0, text.size() - 1), &used);
      if (used != text.size() - 1 || v <= 0) throw bad();
      return v * (text.back() == 'h' ? 3600 : text.back() == 'm' ? 60 : 1);
    }
    std::vector<double> parts;
    std::size_t start = 0;
    while (true) {
      const std::size_t colon = text.find(':', start);
      const std::string piece = text.substr(start, colon - start);
      std::size_t used = 0;
      parts.push_back(std::stod(piece, &used));
      if (used != piece.size() || parts.back() < 0) throw bad();
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
    if (parts.size() > 4) throw bad();
    const double unit[] = {1, 60, 3600, 86400};
    double s = 0;
    for (std::size_t k = 0; k < parts.size(); ++k) s += parts[parts.size() - 1 - k] * unit[k];
    if (s <= 0) throw bad();
    return s;
  } catch (const std::invalid_argument&) {
    throw bad();
  } catch (const std::out_of_range&) {
    throw bad();
  }
}

} // namespace segdem
