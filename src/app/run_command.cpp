#include "segdem/app/commands.hpp"
#include "segdem/app/output_schedule.hpp"
#include "segdem/app/stop_conditions.hpp"
#include "segdem/io/checkpoint.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/deck_diff.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/io/progress.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/simulation.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace segdem {

namespace {

namespace fs = std::filesystem;

// Thrown for a problem with the user's request (exit 2, no run).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Rank 0 checks; every rank learns the verdict (an empty string means "fine").
void agree(const Comm& comm, std::string problem) {
  std::vector<char> msg(problem.begin(), problem.end());
  comm.broadcast_bytes(msg, 0);
  if (!msg.empty()) throw UsageError(std::string(msg.begin(), msg.end()));
}

// With --overwrite the user asked to replace the old run: remove segdem's own files (snapshots,
// checkpoints, the XDMF index, final states) so none of them can be taken for the new run's.
void remove_run_outputs(const std::string& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name.rfind("snap_", 0) == 0 || name.rfind("checkpoint_", 0) == 0 ||
                      name.rfind("final", 0) == 0 || name == "particles.xdmf";
    if (ours && entry.is_regular_file()) fs::remove(entry.path());
  }
}

void prepare_new_output_dir(const Comm& comm, const std::string& dir, bool overwrite) {
  std::string problem;
  if (comm.is_root()) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !overwrite)
      problem = "output directory '" + dir +
                "' already exists; choose another --out, continue it with --resume " + dir +
                ", or pass --overwrite to write into it";
    else if (!fs::create_directories(dir, ec) && ec)
      problem = "cannot create output directory '" + dir + "': " + ec.message();
    else if (overwrite)
      remove_run_outputs(dir);
  }
  agree(comm, problem);
}

// The newest checkpoint of dir that reads completely (falls back to the other slot). Rank 0
// chooses the file; every rank reads it and they agree that all reads succeeded.
CheckpointData load_newest_checkpoint(const Comm& comm, const std::string& dir, std::string& path) {
  std::string notes, problem;
  if (comm.is_root() && !fs::is_directory(dir))
    problem = "--resume " + dir + ": no such run directory";
  agree(comm, problem);
  std::vector<std::string> candidates;
  if (comm.is_root()) {
    const std::string newest = newest_checkpoint(dir, notes);
    if (!newest.empty()) {
      candidates.push_back(newest);
      const std::string other =
          newest == checkpoint_path(dir, 0) ? checkpoint_path(dir, 1) : checkpoint_path(dir, 0);
      if (fs::exists(other)) candidates.push_back(other);
    }
  }
  std::string joined;
  for (const std::string& c : candidates) joined += c + "\n";
  std::vector<char> buf(joined.begin(), joined.end());
  comm.broadcast_bytes(buf, 0);
  std::istringstream in(std::string(buf.begin(), buf.end()));
  for (std::string candidate; std::getline(in, candidate);) {
    CheckpointData data;
    std::string failure;
    try {
      data = read_checkpoint(candidate);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (!comm.any(!failure.empty())) {
      path = candidate;
      return data;
    }
    notes +=
        "cannot read " + candidate + (failure.empty() ? " on another rank" : ": " + failure) + "\n";
  }
  throw UsageError("--resume " + dir + ": no valid checkpoint (checkpoint_a.h5 / checkpoint_b.h5)" +
                   (notes.empty() ? std::string() : ":\n" + notes));
}

void check_resumable(const CheckpointData& c, const Scene& scene, const RunOptions& opt) {
  std::vector<std::string> allowed = kNonPhysicsKeys;
  allowed.insert(allowed.end(), opt.allow_deck_change.begin(), opt.allow_deck_change.end());
  const std::vector<std::string> diff =
      deck_differences(c.header.deck_text, scene.resolved_toml, allowed);
  if (diff.empty()) return;
  std::string msg = "--resume " + opt.resume_dir + ": the deck " + opt.deck +
                    " differs from the one the checkpoint was written with:\n";
  for (const std::string& d : diff) msg += "  " + d + "\n";
  msg += "(time.duration, output.*, checkpoint.* and init.from may change freely; allow another "
         "key with --allow-deck-change KEY)";
  throw UsageError(msg);
}

// A resumed run that reaches its end again keeps the earlier final state under its step.
void keep_previous_final(const std::string& path) {
  if (!fs::exists(path)) return;
  std::string kept = path + ".previous";
  try {
    const SnapshotData old = read_snapshot(path, SnapshotFields::Identity);
    kept = (fs::path(path).parent_path() / ("final_step_" + std::to_string(old.meta.step) + ".h5"))
               .string();
  } catch (const std::exception&) {
  }
  std::error_code ec;
  fs::rename(path, kept, ec);
}

// The feed region stays blocked (the heap reached the inlet, or the rate is more than the inlet
// can take): say so once, while the run goes on.
void warn_persistent_shortfall(const Simulation& sim, bool& warned) {
  constexpr std::int64_t kEvents = 50;
  const FeedState& f = sim.feed().state();
  if (warned || f.consecutive_short < kEvents) return;
  warned = true;
  if (sim.comm().is_root())
    std::cerr << "warning: the feed could not place all it owed for " << kEvents
              << " events in a row (at t = " << sim.time() << " s, " << f.inserted
              << " inserted): the insertion region is crowded or blocked; lower feed.mass_rate "
                 "or enlarge the region\n";
}

void print_feed_report(const Simulation& sim, std::ostream& out) {
  const FeedState& f = sim.feed().state();
  out << "feed: " << f.events << " events, " << f.inserted << " particles inserted ("
      << f.inserted_mass << " kg), " << f.shortfall_events
      << " events could not place all they asked for";
  if (sim.scene().feed.enabled && sim.scene().feed.target_count > 0 &&
      f.inserted < sim.scene().feed.target_count)
    out << "; WARNING: target of " << sim.scene().feed.target_count << " not reached";
  out << "\n";
}

int run(const RunOptions& opt, const Comm& comm) {
  const Scene scene = read_deck(opt.deck, opt.overrides);
  const bool resuming = !opt.resume_dir.empty();
  const std::string dir = resuming ? opt.resume_dir : opt.out_dir;
  const double walltime = opt.walltime.empty() ? 0.0 : parse_walltime(opt.walltime);
  std::optional<CheckpointData> restart;
  std::string restart_path;
  if (resuming) {
    restart = load_newest_checkpoint(comm, dir, restart_path);
    check_resumable(*restart, scene, opt);
    validate_checkpoint(*restart, restart_path, static_cast<int>(scene.species.size()),
                        scene.domain_lo, scene.domain_hi);
  } else {
    prepare_new_output_dir(comm, dir, opt.overwrite);
  }
  std::ostream& log = std::cout;
  Simulation sim(scene, comm);
  OutputSchedule output(sim, dir);
  if (restart) {
    const CheckpointHeader& h = restart->header;
    sim.restore(h.step, h.next_id, h.expected, h.feed, restart->particles, restart->records);
    output.resume_from(h, restart_path, comm);
    restart.reset(); // free the global copy
  }
  if (comm.is_root()) {
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    if (sim.pack_shortfall() > 0)
      std::cerr << "warning: [pack] placed " << scene.pack.count - sim.pack_shortfall() << " of "
                << scene.pack.count << " particles: the pack box is full at this density "
                << "(enlarge pack.lo/pack.hi or raise pack.max_attempts)\n";
    print_header(sim, log);
    if (resuming) log << "resumed from " << restart_path << " at step " << sim.step_index() << "\n";
    log << "resolved deck:\n" << scene.resolved_toml << "\n";
    if (!resuming) std::ofstream(fs::path(dir) / "deck.resolved.toml") << scene.resolved_toml;
  }
  StopConditions stop(dir, walltime);
  Progress progress(sim, log, scene.output.progress_interval);
  const std::int64_t n = sim.steps_total();
  if (!resuming && scene.output.snapshot_interval > 0) output.snapshot(sim); // the initial state
  StopReason reason = StopReason::None;
  bool shortfall_warned = false;
  while (sim.step_index() < n) {
    sim.step();
    progress.maybe_print(sim);
    {
      ScopedPhase t(sim.timers(), Phase::Output);
      output.after_step(sim);
    }
    warn_persistent_shortfall(sim, shortfall_warned);
    if (sim.step_index() % 10 == 0 && (reason = stop.poll(comm)) != StopReason::None) break;
  }
  progress.print_now(sim);
  const double wall = progress.elapsed();
  {
    ScopedPhase t(sim.timers(), Phase::Output);
    stop.note_checkpoint_seconds(output.checkpoint(sim)); // before the final state, never after
    if (reason == StopReason::None && scene.output.final_state) {
      const std::string final_path = (fs::path(dir) / "final.h5").string();
      if (comm.is_root()) keep_previous_final(final_path);
      write_snapshot(comm, final_path, sim.particles(), snapshot_meta(sim));
    }
  }
  const std::int64_t memory = comm.sum(static_cast<std::int64_t>(sim.memory_bytes()));
  print_timing_table(sim, comm, wall, log);
  if (comm.is_root()) {
    print_feed_report(sim, log);
    log << "performance: " << progress.ns_per_particle_step()
        << " ns per particle-step (core time), " << sim.rebuilds() << " neighbour rebuilds, "
        << (sim.particles_expected() > 0
                ? static_cast<double>(memory) / static_cast<double>(sim.particles_expected())
                : 0.0)
        << " bytes per particle\n";
    if (reason != StopReason::None)
      log << "stopped at step " << sim.step_index() << " by " << describe(reason) << "; checkpoint "
          << output.last_checkpoint() << "; continue with: segdem run " << opt.deck << " --resume "
          << dir << "\n";
    else
      log << "final state: " << (fs::path(dir) / "final.h5").string() << "\n";
  }
  return 0;
}

} // namespace

int run_command(const RunOptions& opt) {
  const Comm comm;
  try {
    return run(opt, comm);
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const UsageError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const ParticleStateError& e) {
    if (comm.is_root())
      std::cerr << "error: --resume: the checkpoint is damaged: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const LostParticleError& e) {
    if (std::string(e.what()).size() > 0) std::cerr << "error: " << e.what();
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error (rank " << comm.rank() << "): " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 4);
    return 4;
  }
}

} // namespace segdem
