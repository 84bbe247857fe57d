#include "segdem/app/balance_log.hpp"
#include "segdem/app/commands.hpp"
#include "segdem/app/output_schedule.hpp"
#include "segdem/app/state_check.hpp"
#include "segdem/app/stop_conditions.hpp"
#include "segdem/io/checkpoint.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/deck_diff.hpp"
#include "segdem/io/particle_state.hpp"
#include "segdem/io/progress.hpp"
#include "segdem/io/write_error.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/simulation.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace segdem {

namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kFiniteCheckEvery = 10; // steps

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
                      name.rfind("final", 0) == 0 || name.rfind("nonfinite_", 0) == 0 ||
                      name.rfind("lost_", 0) == 0 || name == "particles.xdmf" ||
                      name == kDeckChangesFile || name == "balance.csv" || name == "rebalance.csv";
    if (ours && entry.is_regular_file()) fs::remove(entry.path());
  }
}

void prepare_new_output_dir(const Comm& comm, const std::string& dir, bool overwrite) {
  std::string problem;
  if (comm.is_root()) {
    std::error_code ec;
    const bool resumable =
        fs::exists(checkpoint_path(dir, 0), ec) || fs::exists(checkpoint_path(dir, 1), ec);
    if (fs::exists(dir, ec) && !overwrite)
      problem = "output directory '" + dir + "' already exists" +
                (resumable ? "; choose another --out, continue it with --resume " + dir + ","
                           : " and holds no checkpoint to continue from; choose another --out") +
                " or pass --overwrite to write into it";
    else if (!fs::create_directories(dir, ec) && ec)
      problem = "cannot create output directory '" + dir + "': " + ec.message();
    else if (overwrite)
      remove_run_outputs(dir);
  }
  agree(comm, problem);
}

// A resume's state: the checkpoint it continues from and this rank's own part of it.
struct Resume {
  std::string path;
  CheckpointHeader header;
  OwnedCheckpoint owned;
  std::string decomposition; // which cell -> rank map the run continues on, for the log
  std::string map_warning;   // a stored map that could not be used, why
  std::string skipped;       // checkpoints that could not be read, why (one per line)
};

// Continue on the checkpoint's cell -> rank map when it is for this rank count and this grid
// (a rebalanced run resumes on its rebalanced map), else on the default one. Results do not
// depend on the map.
void choose_map(const CheckpointReader& reader, Simulation& sim,
                const std::vector<int>& default_owner, Resume& r) {
  const CellMap& m = reader.stored_map();
  const auto grid = [](const std::array<int, 3>& d) {
    return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
  };
  const std::array<int, 3> dims = sim.decomposition().grid().dims();
  const int ranks = sim.comm().size();
  bool use = false;
  if (!reader.map_problem().empty()) {
    r.decomposition = "the default map (the checkpoint's map cannot be used)";
    r.map_warning = "the cell->rank map of " + reader.path() + " cannot be used (" +
                    reader.map_problem() + "); the run continues on the default map";
  } else if (m.empty()) {
    r.decomposition = "the default map (the checkpoint holds no cell->rank map)";
  } else if (m.n_ranks != ranks) {
    r.decomposition = "the default map (the checkpoint's map is for " + std::to_string(m.n_ranks) +
                      " ranks, this run has " + std::to_string(ranks) + ")";
  } else if (m.dims != dims) {
    r.decomposition = "the default map (the checkpoint's map is for a grid of " + grid(m.dims) +
                      " cells, this run's is " + grid(dims) + ")";
  } else {
    use = true;
    r.decomposition = "the checkpoint's cell->rank map (" + std::to_string(m.n_ranks) + " ranks, " +
                      grid(m.dims) + " cells)";
  }
  std::vector<int> owner = use ? std::vector<int>(m.owner.begin(), m.owner.end()) : default_owner;
  if (owner != sim.decomposition().owners()) sim.set_cell_owners(std::move(owner));
}

// The newest checkpoint of dir that reads completely (falls back to the other slot). Rank 0
// chooses the file; every rank reads its own part of it in parallel (CheckpointReader), and
// every failure is agreed, so the ranks go on or stop together.
Resume load_resume(const Comm& comm, const std::string& dir, Simulation& sim) {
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
  const Scene& scene = sim.scene();
  const std::vector<int> default_owner = sim.decomposition().owners();
  std::istringstream in(std::string(buf.begin(), buf.end()));
  for (std::string candidate; std::getline(in, candidate);) {
    try {
      CheckpointReader reader(comm, candidate);
      Resume r;
      choose_map(reader, sim, default_owner, r);
      r.owned = reader.read_owned(sim.decomposition(), static_cast<int>(scene.species.size()),
                                  scene.domain_lo, scene.domain_hi);
      r.path = candidate;
      r.header = reader.header();
      r.skipped = notes;
      return r;
    } catch (const CheckpointReadError& e) { // agreed: every rank tries the next one
      notes += "cannot read " + candidate + ": " + e.what() + "\n";
    }
  }
  throw UsageError("--resume " + dir + ": no valid checkpoint (checkpoint_a.h5 / checkpoint_b.h5)" +
                   (notes.empty() ? std::string(": there is none (the run stopped before its "
                                                "first checkpoint, or this is no run folder)")
                                  : ":\n" + notes) +
                   "\nnothing to continue from: start the run again with --out " + dir +
                   " --overwrite");
}

// Returns the physics changes the user allowed with --allow-deck-change (empty: none).
std::vector<std::string> check_resumable(const CheckpointHeader& h, const Scene& scene,
                                         const RunOptions& opt) {
  std::vector<std::string> allowed = non_physics_keys();
  allowed.insert(allowed.end(), opt.allow_deck_change.begin(), opt.allow_deck_change.end());
  const std::vector<std::string> diff = deck_differences(h.deck_text, scene.resolved_toml, allowed);
  if (diff.empty()) return deck_differences(h.deck_text, scene.resolved_toml, non_physics_keys());
  std::string msg = "--resume " + opt.resume_dir + ": the deck " + opt.deck +
                    " differs from the one the checkpoint was written with:\n";
  for (const std::string& d : diff) msg += "  " + d + "\n";
  msg += "(time.duration, output.*, checkpoint.*, balance.* and init.from may change freely; "
         "allow another key with --allow-deck-change KEY)";
  throw UsageError(msg);
}

// The shortest text that reads back as the same double.
std::string num(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A resume that changes the physics deliberately (--allow-deck-change) is recorded in
// RUN/deck_changes.toml, so that segdem-merge accepts snapshots on both sides of the change
// (and records it in the merged file). Rank 0 appends one [[change]]; written whole to a .part
// file and renamed, so an earlier record is never lost.
void record_deck_change(const std::string& dir, std::int64_t step, const std::string& old_deck,
                        const std::string& new_deck, const std::vector<std::string>& allowed,
                        const std::vector<std::string>& differences) {
  const fs::path path = fs::path(dir) / kDeckChangesFile;
  std::string text;
  if (fs::exists(path)) {
    std::ifstream in(path);
    std::ostringstream all;
    all << in.rdbuf();
    text = all.str();
  } else {
    text = "# Deliberate deck changes of this run (segdem run --resume --allow-deck-change).\n"
           "# segdem-merge accepts a change of deck_sha256 between snapshots only if it is here.\n";
  }
  text += "\n[[change]]\nstep = " + std::to_string(step) +
          "\nfrom_deck_sha256 = " + toml_string(physics_fingerprint(old_deck)) +
          "\nto_deck_sha256 = " + toml_string(physics_fingerprint(new_deck)) + "\nallowed = [";
  for (std::size_t k = 0; k < allowed.size(); ++k)
    text += (k ? ", " : "") + toml_string(allowed[k]);
  text += "]\ndifferences = [";
  for (std::size_t k = 0; k < differences.size(); ++k)
    text += (k ? ", " : "") + toml_string(differences[k]);
  text += "]\n";
  const std::string part = path.string() + ".part";
  {
    std::ofstream out(part, std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + part);
  }
  fs::rename(part, path);
}

// The --set overrides a run was started (or last resumed) with, from the comments of the
// resolved deck stored in its checkpoint ("# override: --set key=value").
std::vector<std::string> recorded_overrides(const std::string& resolved) {
  std::vector<std::string> out;
  std::istringstream in(resolved);
  const std::string tag = "# override: --set ";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(tag, 0) == 0) out.push_back(line.substr(tag.size()));
  return out;
}

// One line for the log: what runs (the whole resolved deck is in its file).
std::string deck_summary(const Scene& s) {
  std::string species;
  for (const SpeciesSpec& sp : s.species)
    species += (species.empty() ? "" : ", ") + sp.name + " " + num(sp.diameter * 1e3) + " mm";
  std::string sources;
  const auto add = [&sources](const std::string& x) {
    sources += (sources.empty() ? "" : ", ") + x;
  };
  if (s.init.enabled) add(std::to_string(s.init.particles.size()) + " from [init]");
  if (s.pack.enabled) add("pack of " + std::to_string(s.pack.count));
  if (!s.particles.empty()) add(std::to_string(s.particles.size()) + " [[particle]]");
  if (s.feed.enabled) add("feed " + num(s.feed.mass_rate) + " kg/s");
  return s.name + ": " + std::to_string(s.species.size()) + " species (" + species + "), " +
         std::to_string(s.walls.size()) + (s.walls.size() == 1 ? " wall, " : " walls, ") +
         (sources.empty() ? "no particles" : sources) + ", dt " + num(s.time.dt) + " s, duration " +
         num(s.time.duration) + " s (" + num(std::round(s.time.duration / s.time.dt)) + " steps)";
}

std::string set_args(const std::vector<std::string>& overrides) {
  std::string out;
  for (const std::string& o : overrides) {
    const bool plain = o.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_.=+-[]") == std::string::npos;
    std::string quoted = "'";
    for (char c : o) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += " --set " + (plain ? o : quoted + "'");
  }
  return out;
}

// The state as it is (with forces) for a post-mortem, as DIR/PREFIX_step_NNNNNNNNN.h5 (never a
// checkpoint or a final state). Collective. Returns what was written, for the message.
std::string write_post_mortem(const Simulation& sim, const std::string& dir, const char* prefix) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_step_%09lld.h5", prefix,
                static_cast<long long>(sim.step_index()));
  const std::string path = (fs::path(dir) / name).string();
  try {
    SnapshotOptions opt;
    opt.forces = true;
    write_snapshot(sim.comm(), path, sim.particles(), snapshot_meta(sim), opt);
    return "the last state written to " + path;
  } catch (const std::exception& e) {
    return "could not write the last state to " + path + ": " + e.what();
  }
}

// Stops the run on a non-finite state: writes what there is for a post-mortem and throws on
// every rank.
[[noreturn]] void stop_non_finite(const Simulation& sim, const std::string& dir,
                                  const NonFiniteParticle& bad, const char* when) {
  std::vector<std::string> names;
  for (const SpeciesSpec& sp : sim.scene().species) names.push_back(sp.name);
  const std::string written = write_post_mortem(sim, dir, "nonfinite");
  std::ostringstream msg;
  msg << "the state is not finite at step " << sim.step_index() << " (t = " << sim.time() << " s, "
      << when << "): " << describe(bad, names)
      << ". The run stops: nothing after this step can be trusted. Likely causes: particles "
         "that start overlapping or coincident, dt too large for the stiffest contact, or "
         "absurd material values. "
      << written << "; the checkpoints and snapshots written before are kept.";
  throw NonFiniteStateError(msg.str());
}

void check_finite(const Simulation& sim, const std::string& dir, const char* when) {
  if (const auto bad = find_non_finite(sim.particles(), sim.comm()))
    stop_non_finite(sim, dir, *bad, when);
}

std::string set_args(const std::vector<std::string>& overrides);

void log_complete(std::ostream& log, const std::string& dir, const std::string& at,
                  const Scene& scene, const RunOptions& opt) {
  std::vector<std::string> keep; // every override but the duration, which the hint replaces
  for (const std::string& o : opt.overrides)
    if (o.rfind("time.duration=", 0) != 0) keep.push_back(o);
  log << "run " << dir << " is already complete: " << at
      << ", the end of time.duration = " << num(scene.time.duration)
      << " s; nothing to do, nothing written.\n"
      << "To run it longer: segdem run " << opt.deck << " --resume " << dir << set_args(keep)
      << " --set time.duration=<a longer time in s>\n";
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

// ", blocked by species small (12 events), large (3 events)", or "" if no event was blocked.
std::string blocked_by(const Simulation& sim) {
  std::string out;
  const std::vector<std::int64_t>& blocked = sim.feed().blocked_events();
  for (std::size_t k = 0; k < blocked.size(); ++k)
    if (blocked[k] > 0)
      out += (out.empty() ? ", blocked by species " : ", ") + sim.scene().species[k].name + " (" +
             std::to_string(blocked[k]) + (blocked[k] == 1 ? " event)" : " events)");
  return out;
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
              << " inserted): the insertion region is crowded or blocked" << blocked_by(sim)
              << "; lower feed.mass_rate or enlarge the region\n";
}

void print_feed_report(const Simulation& sim, std::ostream& out) {
  const FeedState& f = sim.feed().state();
  out << "feed: " << f.events << " events, " << f.inserted << " particles inserted ("
      << f.inserted_mass << " kg), " << f.shortfall_events
      << " events could not place all they asked for" << blocked_by(sim);
  if (sim.scene().feed.enabled && sim.scene().feed.target_count > 0 &&
      f.inserted < sim.scene().feed.target_count)
    out << "; WARNING: target of " << sim.scene().feed.target_count << " not reached";
  out << "\n";
}

// This process's peak resident set (VmHWM of /proc/self/status) in bytes; -1 where unknown.
std::int64_t peak_resident_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024; // "VmHWM: N kB"
  return -1;
}

std::string mib(std::int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

// Collective: the peak resident set of every rank so far, printed by rank 0 (every rank with
// --report-memory, else the largest and the smallest).
void report_memory(const Comm& comm, const char* when, std::ostream& log, bool every = true) {
  const std::vector<std::int64_t> peak = comm.all_gather(peak_resident_bytes());
  if (!comm.is_root() || peak.empty() || peak[0] < 0) return;
  log << "memory " << when << ": peak resident set (VmHWM)";
  if (every) {
    for (std::size_t r = 0; r < peak.size(); ++r)
      log << (r ? ", " : " ") << "rank " << r << " " << mib(peak[r]);
  } else {
    const auto hi = std::max_element(peak.begin(), peak.end());
    const auto lo = std::min_element(peak.begin(), peak.end());
    log << " max " << mib(*hi) << " (rank " << hi - peak.begin() << "), min " << mib(*lo)
        << " (rank " << lo - peak.begin() << ")";
  }
  log << "\n";
}

int run(const RunOptions& opt, const Comm& comm) {
  const Scene scene = read_deck(opt.deck, opt.overrides);
  const bool resuming = !opt.resume_dir.empty();
  const std::string dir = resuming ? opt.resume_dir : opt.out_dir;
  const double walltime = opt.walltime.empty() ? 0.0 : parse_walltime(opt.walltime);
  std::optional<Resume> restart;
  std::string restart_path;
  std::vector<std::string> deck_change;
  std::vector<std::string> earlier_overrides;
  std::string decomposition_note, map_warning, skipped_note;
  if (!resuming) prepare_new_output_dir(comm, dir, opt.overwrite);
  std::ostream& log = std::cout;
  Simulation sim(scene, comm);
  if (resuming) { // each rank reads the particles its cells own (under the map the run resumes on)
    restart = load_resume(comm, dir, sim);
    restart_path = restart->path;
    deck_change = check_resumable(restart->header, scene, opt);
    earlier_overrides = recorded_overrides(restart->header.deck_text);
  }
  try {
    select_pair_kernel(sim, opt.pair_kernel, comm.is_root());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  OutputSchedule output(sim, dir);
  if (restart) {
    const CheckpointHeader& h = restart->header;
    // Nothing to do, or less than nothing: say so and write nothing (a complete run resumed by
    // a job chain exits 0; a duration behind the checkpoint is a mistake, exit 2).
    const std::int64_t n_end = sim.steps_total();
    std::ostringstream at;
    at << "its newest checkpoint " << restart_path << " is at step " << h.step << " (t = " << h.time
       << " s)";
    if (h.step > n_end)
      throw UsageError("--resume " + dir + ": time.duration = " + num(scene.time.duration) +
                       " s ends at step " + std::to_string(n_end) + ", before " + at.str() +
                       ": nothing would run; expected time.duration > " + num(h.time) +
                       " s (--set time.duration=...)");
    if (h.step == n_end) {
      if (comm.is_root()) log_complete(std::cout, dir, at.str(), scene, opt);
      if (opt.report_memory) report_memory(comm, "after reading the checkpoint", log);
      return 0;
    }
    sim.restore(h.step, h.next_id, h.expected, h.feed, restart->owned.particles,
                restart->owned.records);
    output.resume_from(h, restart_path, comm);
    if (!deck_change.empty() && comm.is_root()) {
      try { // rank 0 alone: a failure here must not leave the other ranks waiting
        record_deck_change(dir, h.step, h.deck_text, scene.resolved_toml, opt.allow_deck_change,
                           deck_change);
      } catch (const std::exception& e) {
        std::cerr << "warning: could not record the deck change in "
                  << (fs::path(dir) / kDeckChangesFile).string() << " (" << e.what()
                  << "): segdem-merge will refuse to merge across it\n";
      }
    }
    decomposition_note = restart->decomposition;
    map_warning = restart->map_warning;
    skipped_note = restart->skipped;
    restart.reset(); // free the copy read from the file
    if (opt.report_memory) report_memory(comm, "after loading the checkpoint", log);
  }
  if (comm.is_root()) {
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    if (sim.pack_shortfall() > 0)
      std::cerr << "warning: [pack] placed " << scene.pack.count - sim.pack_shortfall() << " of "
                << scene.pack.count << " particles: the pack box is full at this density "
                << "(enlarge pack.lo/pack.hi or raise pack.max_attempts)\n";
    print_header(sim, log);
    if (resuming) {
      log << "resumed from " << restart_path << " at step " << sim.step_index() << "\n";
      log << "decomposition: " << decomposition_note << "\n";
      if (!map_warning.empty()) std::cerr << "warning: " << map_warning << "\n";
      std::istringstream skipped(skipped_note);
      for (std::string line; std::getline(skipped, line);)
        std::cerr << "warning: " << line << " (resumed from " << restart_path
                  << " instead: any steps the skipped file had beyond it are run again)\n";
    }
    for (const std::string& d : deck_change)
      log << "deck change allowed (--allow-deck-change), recorded in "
          << (fs::path(dir) / kDeckChangesFile).string() << ": " << d << "\n";
    // An earlier --set whose key this resume does not set again (by any value) is dropped.
    const auto key_of = [](const std::string& o) { return o.substr(0, o.find('=')); };
    std::vector<std::string> dropped;
    for (const std::string& o : earlier_overrides)
      if (std::none_of(opt.overrides.begin(), opt.overrides.end(),
                       [&](const std::string& now) { return key_of(now) == key_of(o); }))
        dropped.push_back(o);
    if (!dropped.empty())
      std::cerr << "warning: the checkpoint was written by a run with" << set_args(dropped)
                << ", which this resume does not repeat: the deck's value is used (repeat the "
                   "--set to keep it)\n";
    // The whole resolved deck goes to its file (and into every output file); the log gets one
    // line. A resume keeps the file of the start: what it changes is outside the physics, or
    // recorded above as a deck change.
    const std::string resolved = (fs::path(dir) / "deck.resolved.toml").string();
    if (!resuming) std::ofstream(resolved) << scene.resolved_toml;
    log << "scene: " << deck_summary(scene) << "; resolved deck in " << resolved
        << (resuming ? " (as written at the start)" : "") << "\n";
  }
  StopConditions stop(dir, walltime);
  Progress progress(sim, log, scene.output.progress_interval);
  BalanceLog balance_log(sim, dir);
  if (comm.is_root()) balance_log.print_start(sim, log);
  const std::int64_t n = sim.steps_total();
  if (!resuming) sim.prime_forces(); // the initial snapshot shows the forces of the first kick
  check_finite(sim, dir, "in the initial state");
  if (!resuming && scene.output.snapshot_interval > 0) output.snapshot(sim); // the initial state
  StopReason reason = StopReason::None;
  bool shortfall_warned = false;
  while (sim.step_index() < n) {
    try {
      sim.step();
    } catch (const LostParticleError&) {
      // NaN or inf positions look like lost particles: name the real cause when it is that.
      check_finite(sim, dir, "found while a particle was reported lost");
      // Every rank is here (the loss is agreed), so the post-mortem can be written collectively.
      const std::string written = write_post_mortem(sim, dir, "lost");
      if (comm.is_root())
        std::cerr << "post-mortem: " << written
                  << " (the lost particles "
                     "are not in it); earlier output is kept\n";
      throw;
    }
    balance_log.after_step(sim, log);
    progress.maybe_print(sim);
    // Every 10 steps and before anything is written: a scan of the owned particles, ~7 ns per
    // particle measured (30,000 particles, 2-core VM), i.e. 0.25 % of a 285 ns particle-step.
    const std::int64_t k = sim.step_index();
    if (k % kFiniteCheckEvery == 0 || output.writes_at(k)) check_finite(sim, dir, "periodic check");
    {
      ScopedPhase t(sim.timers(), Phase::Output);
      output.after_step(sim);
    }
    warn_persistent_shortfall(sim, shortfall_warned);
    if (sim.step_index() % 10 == 0 && (reason = stop.poll(comm)) != StopReason::None) break;
  }
  progress.print_now(sim);
  check_finite(sim, dir, "before the last checkpoint");
  const std::string stop_file = (fs::path(dir) / "STOP").string();
  if (reason != StopReason::None && comm.is_root() && fs::exists(stop_file)) {
    // Honoured (also when a signal came first): a STOP file left behind would stop every later
    // --resume again, and a job chain would loop forever.
    std::error_code ec;
    fs::rename(stop_file, stop_file + ".honoured", ec);
    log << (ec ? "could not rename the STOP file " + stop_file + ": " + ec.message() +
                     "; remove it before resuming"
               : "the STOP file was honoured and renamed to " + stop_file + ".honoured")
        << "\n";
  }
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
  // After the last checkpoint and the final state, which the output row counts (a wall time
  // taken before them gave a short resume an output row of 260 %wall and a negative "other").
  const double wall = progress.elapsed();
  print_timing_table(sim, comm, wall, log);
  balance_log.print_summary(sim, wall, log);
  report_memory(comm, "at the end", log, opt.report_memory);
  const std::int64_t handed_over = comm.sum(sim.handovers_at_relists());
  if (comm.is_root()) {
    print_feed_report(sim, log);
    log << "performance: " << progress.ns_per_particle_step()
        << " ns per particle-step (core time), " << sim.rebuilds() << " neighbour rebuilds and "
        << sim.relists() << " re-listings of the movers (" << handed_over
        << " particles handed to another rank), "
        << (sim.particles_expected() > 0
                ? static_cast<double>(memory) / static_cast<double>(sim.particles_expected())
                : 0.0)
        << " bytes per particle\n";
    if (reason != StopReason::None)
      log << "stopped at step " << sim.step_index() << " by " << describe(reason) << "; checkpoint "
          << output.last_checkpoint() << "; continue with: segdem run " << opt.deck << " --resume "
          << dir << set_args(opt.overrides) << "\n";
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
  } catch (const WriteError& e) { // agreed: every rank is here, none waits in a collective
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 4;
  } catch (const NonFiniteStateError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 3;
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
