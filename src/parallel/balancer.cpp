#include "segdem/parallel/balancer.hpp"

#include "segdem/parallel/partition.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <numeric>

namespace segdem {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Per-cell work (ns per step) and particle counts of this rank's owned particles; zero in the
// cells of other ranks, so a sum over ranks is exact.
void local_cell_work(const CellGrid& grid, const Particles& p, const WorkModel& m,
                     std::vector<double>& work, std::vector<double>& count) {
  work.assign(static_cast<std::size_t>(grid.n_cells()), 0.0);
  count.assign(work.size(), 0.0);
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const auto c = static_cast<std::size_t>(grid.index(grid.coords(p.x[i])));
    work[c] += m.per_particle + m.per_contact * p.contacts[i];
    count[c] += 1;
  }
}

// What rank 0 decided, in a form every rank can rebuild from the broadcast bytes.
std::vector<char> encode(bool applied, const std::vector<int>& owner) {
  std::vector<char> buf(1 + (applied ? owner.size() * sizeof(int) : 0));
  buf[0] = applied ? 1 : 0;
  if (applied) std::memcpy(buf.data() + 1, owner.data(), owner.size() * sizeof(int));
  return buf;
}

} // namespace

Balancer::Balancer(const BalanceSpec& spec, WorkModel model) : spec_(spec), model_(model) {}

BalanceSample Balancer::measure(const Comm& comm, const Decomposition& dec, const Particles& p,
                                std::int64_t step) const {
  const int me = comm.rank();
  const auto cells = static_cast<double>(std::count(dec.owners().begin(), dec.owners().end(), me));
  double work = model_.per_cell * cells;
  for (std::size_t i = 0; i < p.n_owned; ++i)
    work += model_.per_particle + model_.per_contact * p.contacts[i];
  BalanceSample s;
  s.step = step;
  s.rank_work = comm.all_gather(work);
  s.imbalance = imbalance(s.rank_work);
  return s;
}

std::optional<std::vector<int>> Balancer::propose(const Comm& comm, const Decomposition& dec,
                                                  const Particles& p, const BalanceSample& sample,
                                                  double step_clock, RebalanceEvent& event) {
  event = RebalanceEvent{};
  event.step = -1;
  // Seconds per step since the last check on this rank's step clock (rank 0's decides): what a
  // step costs on this machine, in the units the cost is in. (Oversubscribed, the step time
  // follows the total work more than the slowest rank's, so the saving is overstated there.)
  const double seconds_per_step =
      last_check_step_ >= 0 && sample.step > last_check_step_
          ? (step_clock - last_check_clock_) / static_cast<double>(sample.step - last_check_step_)
          : -1.0;
  last_check_step_ = sample.step;
  last_check_clock_ = step_clock;
  // Every rank holds the same sample (all-gathered), so every rank takes the same branch here.
  if (spec_.method == BalanceMethod::Static || comm.size() == 1) return std::nullopt;
  if (sample.imbalance <= spec_.threshold) return std::nullopt;
  if (last_attempt_step_ >= 0 && sample.step - last_attempt_step_ < spec_.min_interval)
    return std::nullopt;
  last_attempt_step_ = sample.step;
  event.step = sample.step;
  event.imbalance_before = sample.imbalance;

  const auto t_graph = std::chrono::steady_clock::now();
  const CellGrid& grid = dec.grid();
  std::vector<double> work, count;
  local_cell_work(grid, p, model_, work, count);
  comm.sum_to_root(work);
  comm.sum_to_root(count);
  std::vector<int> owner;
  bool applied = false;
  if (comm.is_root()) {
    for (double& w : work) w += model_.per_cell;
    event.seconds_graph = seconds_since(t_graph);
    const auto t_part = std::chrono::steady_clock::now();
    const int n = comm.size();
    if (spec_.method == BalanceMethod::Metis) {
      // One cut, not the library's best-of-four: the run repartitions often, and on a hopper grid
      // METIS takes most of a rebalance's time (partition.hpp).
      MetisOptions options;
      options.seed = 7;
      options.ncuts = 1;
      MetisResult r = metis_partition(grid, work, &count, n, 1.03, options);
      event.method = "metis";
      if (r.ok) {
        owner = std::move(r.owner);
      } else {
        event.note = "METIS failed (" + r.note + "), used the space-filling curve; ";
        event.method = "sfc";
      }
    }
    if (owner.empty()) {
      owner = sfc_partition(grid, work, n);
      event.method = "sfc";
    }
    owner = relabel_for_overlap(dec.owners(), owner, n, count);
    event.seconds_partition = seconds_since(t_part);

    const std::vector<double> loads = part_loads(owner, work, n);
    event.imbalance_after = imbalance(loads);
    for (std::size_t c = 0; c < owner.size(); ++c)
      if (owner[c] != dec.owners()[c]) {
        ++event.cells_moved;
        event.particles_to_move += static_cast<std::int64_t>(count[c]);
      }
    event.edge_cut = edge_cut(grid, owner);
    // The gain: the slowest rank's work per step falls from max_before to max_after for as long
    // as the current map has lasted (a map that served long will likely serve long again; right
    // after a change only min_interval counts, so a marginal gain cannot make it thrash). The
    // step time follows the slowest rank, so the measured seconds per step fall by the fraction
    // (max_before - max_after) / max_before (before the first measured interval: the model's ns).
    // The cost: the last rebalance's measured seconds, or before the first one the partitioning
    // just done plus a rebuild, which costs ~8 force passes of the mean rank.
    const double max_before = *std::max_element(sample.rank_work.begin(), sample.rank_work.end());
    const double max_after = *std::max_element(loads.begin(), loads.end());
    const double mean = std::accumulate(loads.begin(), loads.end(), 0.0) / n;
    const std::int64_t horizon = std::max(spec_.min_interval, sample.step - last_change_step_);
    const double step_seconds =
        seconds_per_step > 0 && max_before > 0 ? seconds_per_step : max_before * 1e-9;
    const double saved = max_before > 0 ? (max_before - max_after) / max_before : 0.0;
    const double gain = saved * step_seconds * static_cast<double>(horizon);
    const double cost = last_cost_seconds_ >= 0
                            ? last_cost_seconds_
                            : event.seconds_graph + event.seconds_partition + 8 * mean * 1e-9;
    if (event.imbalance_after >= event.imbalance_before) {
      event.note += "the new map is no better; keeping the current one";
    } else if (spec_.cost_check && gain <= cost) {
      event.note += "predicted gain " + std::to_string(gain) + " s over " +
                    std::to_string(horizon) + " steps does not outweigh the cost " +
                    std::to_string(cost) + " s; keeping the current map";
    } else {
      applied = true;
    }
  }
  std::vector<char> decision = encode(applied, owner);
  comm.broadcast_bytes(decision, 0);
  event.applied = decision[0] != 0;
  if (!event.applied) return std::nullopt;
  last_change_step_ = sample.step;
  owner.resize(static_cast<std::size_t>(grid.n_cells()));
  std::memcpy(owner.data(), decision.data() + 1, owner.size() * sizeof(int));
  return owner;
}

} // namespace segdem
