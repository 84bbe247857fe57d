// What a run writes and when: snapshots at the deck's sim-time interval (with the XDMF index
// rewritten after each), checkpoints on their sim-time or wall-time schedule, alternating
// between two files. Resumed runs continue the numbering and never rewrite a complete
// snapshot.
#pragma once

#include "segdem/io/checkpoint.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/io/xdmf.hpp"
#include "segdem/simulation.hpp"

#include <chrono>
#include <string>
#include <vector>

namespace segdem {

SnapshotMeta snapshot_meta(const Simulation& sim);

class OutputSchedule {
public:
  OutputSchedule(const Simulation& sim, std::string dir);
  // For a resumed run: continue after the checkpoint `header` (read from `checkpoint_file`).
  void resume_from(const CheckpointHeader& header, const std::string& checkpoint_file,
                   const Comm& comm);

  // Called after every step (collective). Returns seconds spent writing.
  double after_step(const Simulation& sim);
  // True when after_step() at this step may write a snapshot or a checkpoint (a wall-clock
  // checkpoint is decided only at multiples of 20 steps).
  bool writes_at(std::int64_t step) const;
  // Writes a checkpoint now (collective); returns its wall time in seconds.
  double checkpoint(const Simulation& sim);
  void snapshot(const Simulation& sim);
  const std::string& last_checkpoint() const { return last_checkpoint_; }

private:
  std::string dir_;
  std::int64_t snapshot_every_ = 0;   // steps; 0: none
  std::int64_t checkpoint_every_ = 0; // steps; 0: none
  double checkpoint_wall_ = 0;        // seconds; 0: none
  std::chrono::steady_clock::time_point last_wall_checkpoint_;
  int next_slot_ = 0;
  std::int64_t next_index_ = 0; // the next snapshot's number
  bool resuming_ = false;
  std::vector<XdmfFrame> frames_;
  std::string last_checkpoint_;
};

} // namespace segdem
