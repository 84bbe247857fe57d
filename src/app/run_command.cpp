#include "segdem/app/commands.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/progress.hpp"
#include "segdem/io/sha256.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/io/xdmf.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/simulation.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

namespace segdem {

namespace {

namespace fs = std::filesystem;

// Rank 0 decides whether the output directory may be used; every rank learns the verdict.
bool prepare_output_dir(const Comm& comm, const std::string& dir, bool overwrite) {
  std::vector<char> msg;
  if (comm.is_root()) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !overwrite) {
      const std::string m = "output directory '" + dir +
                            "' already exists; choose another --out or pass --overwrite to "
                            "write into it";
      msg.assign(m.begin(), m.end());
    } else if (!fs::create_directories(dir, ec) && ec) {
      const std::string m = "cannot create output directory '" + dir + "': " + ec.message();
      msg.assign(m.begin(), m.end());
    }
  }
  comm.broadcast_bytes(msg, 0);
  if (!msg.empty() && comm.is_root())
    std::cerr << "error: " << std::string(msg.begin(), msg.end()) << "\n";
  return msg.empty();
}

SnapshotMeta make_meta(const Simulation& sim, const Comm& comm) {
  const Scene& s = sim.scene();
  const GlobalStats g = sim.stats();
  SnapshotMeta m;
  m.step = sim.step_index();
  m.time = sim.time();
  m.n_ranks = comm.size();
  m.deck_text = s.resolved_toml;
  m.deck_sha256 = sha256_hex(s.resolved_toml);
  for (const SpeciesSpec& sp : s.species) m.species_names.push_back(sp.name);
  m.box_lo = s.domain_lo;
  m.box_hi = s.domain_hi;
  for (std::size_t k = 0; k < g.kinetic_energy.size(); ++k)
    m.observables.emplace_back("kinetic_energy_" + s.species[k].name, g.kinetic_energy[k]);
  m.observables.emplace_back("pair_contacts", static_cast<double>(g.pair_contacts));
  m.observables.emplace_back("wall_contacts", static_cast<double>(g.wall_contacts));
  m.observables.emplace_back("max_overlap_ratio", g.max_overlap_ratio);
  const double mean = static_cast<double>(g.particles) / comm.size();
  m.observables.emplace_back("imbalance", mean > 0 ? g.local_max / mean : 1.0);
  return m;
}

class SnapshotSeries {
public:
  SnapshotSeries(std::string dir, double interval, double dt)
      : dir_(std::move(dir)),
        every_(interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0) {}
  bool due(std::int64_t step) const { return every_ > 0 && step % every_ == 0; }
  void write(const Simulation& sim, const Comm& comm) {
    const std::string name = snapshot_file_name(static_cast<std::int64_t>(frames_.size()));
    write_snapshot(comm, (fs::path(dir_) / name).string(), sim.particles(), make_meta(sim, comm));
    frames_.push_back(XdmfFrame{name, sim.time(), sim.particles_expected()});
    if (comm.is_root()) write_xdmf_series((fs::path(dir_) / "particles.xdmf").string(), frames_);
  }

private:
  std::string dir_;
  std::int64_t every_;
  std::vector<XdmfFrame> frames_;
};

void print_feed_report(const Simulation& sim, std::ostream& out) {
  const FeedState& f = sim.feed().state();
  out << "feed: " << f.events << " events, " << f.inserted << " particles inserted ("
      << f.inserted_mass << " kg), " << f.shortfall_events
      << " events short of what they asked for";
  if (sim.scene().feed.target_count > 0 && f.inserted < sim.scene().feed.target_count)
    out << "; WARNING: target of " << sim.scene().feed.target_count << " not reached";
  out << "\n";
}

} // namespace

int run_command(const RunOptions& opt) {
  const Comm comm;
  Scene scene;
  try {
    scene = read_deck(opt.deck, opt.overrides);
  } catch (const DeckError& e) {
    if (comm.is_root()) std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (!prepare_output_dir(comm, opt.out_dir, opt.overwrite)) return 2;
  std::ostream& log = std::cout;
  try {
    Simulation sim(scene, comm);
    if (comm.is_root()) {
      for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
      print_header(sim, log);
      log << "resolved deck:\n" << scene.resolved_toml << "\n";
      std::ofstream(fs::path(opt.out_dir) / "deck.resolved.toml") << scene.resolved_toml;
    }
    SnapshotSeries snapshots(opt.out_dir, scene.output.snapshot_interval, scene.time.dt);
    Progress progress(sim, log, scene.output.progress_interval);
    const std::int64_t n = sim.steps_total();
    while (sim.step_index() < n) {
      sim.step();
      progress.maybe_print(sim);
      if (snapshots.due(sim.step_index())) {
        ScopedPhase t(sim.timers(), Phase::Output);
        snapshots.write(sim, comm);
      }
    }
    progress.print_now(sim);
    const double wall = progress.elapsed();
    if (scene.output.final_state) {
      ScopedPhase t(sim.timers(), Phase::Output);
      write_snapshot(comm, (fs::path(opt.out_dir) / "final.h5").string(), sim.particles(),
                     make_meta(sim, comm));
    }
    const std::int64_t memory = comm.sum(static_cast<std::int64_t>(sim.memory_bytes()));
    print_timing_table(sim, comm, wall, log);
    if (comm.is_root()) {
      print_feed_report(sim, log);
      log << "performance: " << progress.ns_per_particle_step()
          << " ns per particle-step (core time), " << sim.rebuilds() << " neighbour rebuilds, "
          << (sim.particles_expected() > 0 ? static_cast<double>(memory) / sim.particles_expected()
                                           : 0)
          << " bytes per particle\n"
          << "final state: " << (fs::path(opt.out_dir) / "final.h5").string() << "\n";
    }
    return 0;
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
