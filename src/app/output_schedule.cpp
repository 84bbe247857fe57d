#include "segdem/app/output_schedule.hpp"

#include "segdem/io/deck_diff.hpp"
#include "segdem/io/write_error.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace segdem {

namespace fs = std::filesystem;

namespace {
std::int64_t steps_for(double interval, double dt) {
  return interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}
} // namespace

SnapshotMeta snapshot_meta(const Simulation& sim) {
  const Scene& s = sim.scene();
  const Comm& comm = sim.comm();
  const GlobalStats g = sim.stats();
  SnapshotMeta m;
  m.step = sim.step_index();
  m.time = sim.time();
  m.n_ranks = comm.size();
  m.deck_text = s.resolved_toml;
  m.deck_sha256 = physics_fingerprint(s.resolved_toml);
  for (const SpeciesSpec& sp : s.species) m.species_names.push_back(sp.name);
  m.box_lo = s.domain_lo;
  m.box_hi = s.domain_hi;
  for (std::size_t k = 0; k < g.kinetic_energy.size(); ++k)
    m.observables.emplace_back("kinetic_energy_" + s.species[k].name, g.kinetic_energy[k]);
  m.observables.emplace_back("pair_contacts", static_cast<double>(g.pair_contacts));
  m.observables.emplace_back("wall_contacts", static_cast<double>(g.wall_contacts));
  m.observables.emplace_back("max_overlap_ratio", g.max_overlap_ratio);
  m.observables.emplace_back("imbalance", g.imbalance); // modelled work, max/mean over ranks
  return m;
}

OutputSchedule::OutputSchedule(const Simulation& sim, std::string dir)
    : dir_(std::move(dir)),
      snapshot_every_(steps_for(sim.scene().output.snapshot_interval, sim.scene().time.dt)),
      checkpoint_every_(steps_for(sim.scene().checkpoint.interval, sim.scene().time.dt)),
      checkpoint_wall_(sim.scene().checkpoint.wall_interval),
      last_wall_checkpoint_(std::chrono::steady_clock::now()) {}

void OutputSchedule::resume_from(const CheckpointHeader& header, const std::string& checkpoint_file,
                                 const Comm& comm) {
  // Rank 0 reads the headers of the earlier snapshots and tells the others (one reader, not N).
  std::string listing;
  if (comm.is_root()) {
    for (std::int64_t k = 0; k < header.snapshot_count; ++k) {
      const std::string name = snapshot_file_name(k);
      try {
        const SnapshotData d =
            read_snapshot((fs::path(dir_) / name).string(), SnapshotFields::Header);
        listing += name + " " + std::to_string(d.meta.time) + " " + std::to_string(d.n) + "\n";
      } catch (const std::exception& e) {
        std::cerr << "warning: earlier snapshot left out of particles.xdmf: " << e.what() << "\n";
      }
    }
  }
  std::vector<char> buf(listing.begin(), listing.end());
  comm.broadcast_bytes(buf, 0);
  std::istringstream in(std::string(buf.begin(), buf.end()));
  frames_.clear();
  XdmfFrame f;
  while (in >> f.h5_file >> f.time >> f.n) frames_.push_back(f);
  // Later snapshots are numbered after all the earlier ones, present or not.
  next_index_ = header.snapshot_count;
  // Write the next checkpoint into the other slot, so the one resumed from survives.
  next_slot_ = checkpoint_file == checkpoint_path(dir_, 0) ? 1 : 0;
  last_checkpoint_ = checkpoint_file;
  resuming_ = true;
}

void OutputSchedule::snapshot(const Simulation& sim) {
  const std::string name = snapshot_file_name(next_index_++);
  const std::string path = (fs::path(dir_) / name).string();
  // A resumed run reproduces the snapshots written after its checkpoint bit for bit: keep such
  // a complete one as it is, if it was written with the same deck at the same step.
  bool keep = false;
  if (resuming_ && sim.comm().is_root() && fs::exists(path)) {
    try {
      const SnapshotData d = read_snapshot(path, SnapshotFields::Header);
      keep = d.meta.step == sim.step_index() &&
             d.meta.deck_sha256 == physics_fingerprint(sim.scene().resolved_toml);
    } catch (const std::exception&) {
      keep = false;
    }
  }
  keep = sim.comm().any(keep);
  if (!keep) {
    SnapshotOptions opt;
    opt.forces = sim.scene().output.snapshot_forces;
    write_snapshot(sim.comm(), path, sim.particles(), snapshot_meta(sim), opt);
  }
  frames_.push_back(XdmfFrame{name, sim.time(), sim.particles_expected()});
  // Rank 0 writes the index; every rank learns whether it could, and stops with it if not.
  const std::string xdmf = (fs::path(dir_) / "particles.xdmf").string();
  std::string problem;
  if (sim.comm().is_root()) {
    try {
      write_xdmf_series(xdmf, frames_);
    } catch (const std::exception& e) {
      problem = e.what();
      if (problem.empty()) problem = "unknown error";
    }
  }
  const Comm::Failure f = sim.comm().first_failure(problem.empty() ? 0 : 1, problem);
  if (f.code != 0)
    throw WriteError("the XDMF index '" + xdmf + "' was not written: " + f.message +
                     "; the earlier index and every snapshot are kept");
}

double OutputSchedule::checkpoint(const Simulation& sim) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckpointHeader h;
  h.step = sim.step_index();
  h.time = sim.time();
  h.dt = sim.scene().time.dt;
  h.next_id = sim.next_id();
  h.expected = sim.particles_expected();
  h.snapshot_count = next_index_;
  h.n_ranks = sim.comm().size();
  h.deck_text = sim.scene().resolved_toml;
  h.deck_sha256 = physics_fingerprint(h.deck_text);
  h.feed = sim.feed().state();
  const std::string path = checkpoint_path(dir_, next_slot_);
  // The current cell -> rank map goes with it, so a resume on as many ranks continues on it.
  write_checkpoint(sim.comm(), path, sim.particles(), sim.history(), h,
                   cell_map(sim.decomposition()));
  last_checkpoint_ = path;
  next_slot_ = 1 - next_slot_;
  last_wall_checkpoint_ = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(last_wall_checkpoint_ - t0).count();
}

bool OutputSchedule::writes_at(std::int64_t step) const {
  return (snapshot_every_ > 0 && step % snapshot_every_ == 0) ||
         (checkpoint_every_ > 0 && step % checkpoint_every_ == 0) ||
         (checkpoint_wall_ > 0 && step % 20 == 0);
}

double OutputSchedule::after_step(const Simulation& sim) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t step = sim.step_index();
  if (snapshot_every_ > 0 && step % snapshot_every_ == 0) snapshot(sim);
  bool due = checkpoint_every_ > 0 && step % checkpoint_every_ == 0;
  if (!due && checkpoint_wall_ > 0 && step % 20 == 0) { // rank 0's clock decides, for all
    int wall_due =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_wall_checkpoint_)
                    .count() >= checkpoint_wall_
            ? 1
            : 0;
    MPI_Bcast(&wall_due, 1, MPI_INT, 0, sim.comm().raw());
    due = wall_due != 0;
  }
  if (due) checkpoint(sim);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace segdem
