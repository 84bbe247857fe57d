// Load rebalancing as the bed fills (design.md 2.2). Every check_every steps the work of each
// rank is measured with a cost model and one collective; when the imbalance (max/mean) passes
// the threshold, rank 0 repartitions the cells (METIS, or a space-filling curve), relabels the
// parts to overlap the old map, and keeps the new map only if the predicted gain (over as many
// steps as the current map has lasted, at least min_interval) outweighs what a rebalance costs. The
// decision is taken on rank 0 and broadcast, so every rank installs the same map. Ownership only:
// no result depends on the map.
#pragma once

#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace segdem {

// Work of one cell per step, in ns: a + b * particles + c * contacts (a contact counted at each
// particle end, walls included). Calibrated from segdem-bench's phase profile of the stream scene
// (decks/bench-stream.toml, 1 rank, this 2-core VM, 2026-12-24; segdem-bench prints the same fit
// for any deck as "work model"): the per-particle phases (feed, integrate, rebuild decision,
// migrate, lists) 11.6 ns per particle-step, the contact phases (pair pass, walls, gather)
// 90.3 ns over 4.28 contact ends per particle, 21.1 ns each; the settled bed gives 7.7 and 20.2.
// A cell costs only at full rebuilds (binning), well under a nanosecond per step: a counts empty
// space a little. The ns are what the gain test compares with the seconds a rebalance takes.
struct WorkModel {
  double per_cell = 0.05;
  double per_particle = 12.0;
  double per_contact = 21.0;
};

// One measurement: the modelled work of every rank (ns per step) and its max/mean.
struct BalanceSample {
  std::int64_t step = 0;
  double imbalance = 1.0;
  std::vector<double> rank_work;
};

// One repartition attempt (applied or not) for the log.
struct RebalanceEvent {
  std::int64_t step = 0;
  bool applied = false;
  std::string method;          // the partitioner that produced the map (or was tried)
  double imbalance_before = 1; // measured
  double imbalance_after = 1;  // predicted by the model for the new map
  std::int64_t cells_moved = 0;
  std::int64_t particles_to_move = 0; // owned particles in cells that change owner
  std::int64_t particles_migrated = 0;
  std::int64_t edge_cut = 0;
  double seconds_graph = 0, seconds_partition = 0, seconds_migrate = 0;
  std::string note; // why a map was kept, or what fell back
};

class Balancer {
public:
  Balancer() = default;
  explicit Balancer(const BalanceSpec& spec, WorkModel model = {});

  const BalanceSpec& spec() const { return spec_; }
  const WorkModel& model() const { return model_; }
  bool due(std::int64_t step) const { return step > 0 && step % spec_.check_every == 0; }

  // Collective (one all-gather): every rank's modelled work from its owned particles.
  BalanceSample measure(const Comm& comm, const Decomposition& dec, const Particles& p,
                        std::int64_t step) const;
  // Collective: after measure(), a better cell -> rank map, or nullopt. `event` is filled when a
  // repartition was computed (event.step < 0 otherwise: nothing was tried).
  // `step_clock` is this rank's cumulative seconds of stepping (the phase timers without output
  // and balancing): its growth between two calls over the steps between them is the measured
  // step time of the gain test (rank 0's is the one used).
  std::optional<std::vector<int>> propose(const Comm& comm, const Decomposition& dec,
                                          const Particles& p, const BalanceSample& sample,
                                          double step_clock, RebalanceEvent& event);
  // After a resume at `step`: the current map starts serving there, no interval is measured yet.
  void restart_at(std::int64_t step) {
    last_change_step_ = step;
    last_check_step_ = -1;
  }
  // The measured seconds of the last applied rebalance (max over ranks): the cost the next
  // decision weighs the predicted gain against.
  void note_cost(double seconds) { last_cost_seconds_ = seconds; }

private:
  BalanceSpec spec_;
  WorkModel model_;
  std::int64_t last_attempt_step_ = -1;
  std::int64_t last_change_step_ = 0; // when the current map was installed (0: the start)
  double last_cost_seconds_ = -1;     // < 0: none measured yet
  std::int64_t last_check_step_ = -1; // the step and step clock of the last propose(), for
  double last_check_clock_ = 0;       // the measured seconds per step
};

} // namespace segdem
