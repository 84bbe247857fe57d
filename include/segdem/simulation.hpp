// The simulation: owns the state of one rank and advances it. One step reads like the
// algorithm (see step()). Talks to other ranks only through Comm, Halo and migrate().
#pragma once

#include "segdem/contact/law_registry.hpp"
#include "segdem/contact_lists.hpp"
#include "segdem/contact_store.hpp"
#include "segdem/force_pass.hpp"
#include "segdem/insertion.hpp"
#include "segdem/materials.hpp"
#include "segdem/neighbor.hpp"
#include "segdem/parallel/balancer.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/parallel/halo.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"
#include "segdem/timers.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace segdem {

// The cells the Simulation builds for a scene: edge neighbor.cell_size if set, else largest
// diameter + skin, or 1.5 x the largest diameter + skin with a feed (never below largest
// diameter + skin), tiling the domain.
CellGrid engine_grid(const Scene& scene);

// Global figures of the current state (collective to compute; used for reports only, never fed
// back into the dynamics).
struct GlobalStats {
  std::int64_t particles = 0;
  std::vector<double> kinetic_energy; // per species, translational + rotational, J
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
  double max_overlap_ratio = 0;
  double max_speed = 0;
  std::int64_t local_max = 0, local_min = 0; // owned particles per rank, max and min
  double imbalance = 1;                      // modelled work, max/mean over ranks (balancer)
};

class Simulation {
public:
  Simulation(const Scene& scene, const Comm& comm);

  void step();
  void run_steps(std::int64_t n);
  // Evaluates the forces and torques of the initial state once, so the first half-kick feels
  // the contacts of explicitly placed overlapping particles (allow_overlap), not only gravity.
  // Called by the first step(); idempotent; a no-op after restore() of a step > 0 (the
  // checkpoint carries the forces). Collective.
  void prime_forces();
  std::int64_t steps_total() const; // duration / dt
  std::int64_t step_index() const { return step_; }
  double time() const { return static_cast<double>(step_) * scene_.time.dt; }

  GlobalStats stats() const; // collective
  const Particles& particles() const { return p_; }
  const Scene& scene() const { return scene_; }
  const Comm& comm() const { return comm_; }
  const MaterialTable& materials() const { return materials_; }
  const Decomposition& decomposition() const { return dec_; }
  const Halo& halo() const { return halo_; }
  // Installs a new cell -> rank map (ownership only: results do not depend on it). The next
  // step rebuilds, migrating particles and history and making a new halo plan. Collective in
  // effect: every rank must install the same map before the next step.
  void set_cell_owners(std::vector<int> owner);
  const Balancer& balancer() const { return balancer_; }
  // The latest imbalance measurement and how many were made (one per check_every steps; only
  // the latest is kept, so a long run does not accumulate them), and the repartition attempts
  // so far (identical on every rank, except the descriptive fields rank 0 alone fills in).
  const BalanceSample& last_balance_sample() const { return last_sample_; }
  std::int64_t balance_checks() const { return balance_checks_; }
  const std::vector<RebalanceEvent>& rebalance_events() const { return rebalance_events_; }
  const Feed& feed() const { return feed_; }
  const PhaseTimers& timers() const { return timers_; }
  PhaseTimers& timers() { return timers_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  // Re-listings of the movers (relist.hpp) instead of full rebuilds; set_relisting(false) makes
  // every list update a full rebuild (the results are bitwise the same).
  std::int64_t relists() const { return relists_; }
  // Ghost copies a re-listing sent to a rank a mover came next to (this rank's).
  std::int64_t copies_sent_at_relists() const { return copies_sent_; }
  std::int64_t copies_dropped_at_relists() const { return copies_dropped_; }
  // Particles this rank handed to another owner at re-listings (instead of a full rebuild).
  std::int64_t handovers_at_relists() const { return handovers_; }
  // The contact history records that went with them, with partners and with walls.
  std::int64_t pair_history_handed_over() const { return handed_pair_; }
  std::int64_t wall_history_handed_over() const { return handed_wall_; }
  // Copies here whose particle was handed from one other rank to another.
  std::int64_t new_owners_learned() const { return owners_learned_; }
  void set_relisting(bool on) { relisting_ = on; }
  // Whether the per-step halo refresh ships only the copies the lists read (Halo::select;
  // the default) or every copy (bitwise the same results; for comparing the cost), and, for
  // tests, whether the unlisted copies' refreshed fields are set to NaN (a count to -1) until
  // the next full refresh. Both must be set alike on every rank.
  void set_listed_refresh(bool on) { listed_refresh_ = on; }
  void set_poison_unlisted_ghosts(bool on) { halo_.set_poison_unlisted(on); }
  // After every re-listing, checks from scratch that each particle's copies are where a full
  // rebuild would put them, with the owner's reference (tests; collective; std::logic_error).
  void set_check_copies(bool on) { check_copies_ = on; }
  std::int64_t list_insertions() const { return list_insertions_; }
  // The touching pairs this rank evaluated at the last force pass (a pair with a ghost is
  // evaluated on both ranks) and the candidate pairs of its list.
  std::size_t touching_pairs_here() const { return touch_.pair.size(); }
  std::size_t candidate_pairs_here() const { return pairs_.size(); }
  // The pair pass in use (SIMD where the CPU allows it; both give bitwise the same results).
  PairKernel pair_kernel() const { return kernel_; }
  const std::string& pair_kernel_note() const { return kernel_note_; }
  void set_pair_kernel(PairKernel k) { kernel_ = k; }
  std::int64_t particles_expected() const { return expected_; }
  std::size_t memory_bytes() const; // this rank's particle and contact storage
  ParticleId next_id() const { return next_id_; }
  // Particles the one-shot pack could not place (the box was full).
  std::int64_t pack_shortfall() const { return pack_shortfall_; }

  // Contact history of the owned particles' touching contacts (for checkpoints).
  std::vector<HistoryRecord> history() const;
  // Replaces the state by a checkpointed one (every rank keeps what its cells own of `all`: the
  // whole global state, or only its own particles as a parallel resume reads them). The next step
  // rebuilds the lists from the records.
  void restore(std::int64_t step, ParticleId next_id, std::int64_t expected, const FeedState& feed,
               const Particles& all, const std::vector<HistoryRecord>& records);

private:
  void insert(const std::vector<NewParticle>& fresh);
  void insert_into_lists(const std::vector<NewParticle>& fresh); // lists must be current
  void clear_lists(); // the lists index particle slots: after slots change they are stale
  void feed_event();
  void kick_drift();
  void kick();
  enum class ListUpdate { None = 0, Movers = 1, Full = 2 }; // a global max: the strongest wins
  ListUpdate list_update_due() const;                       // collective
  void rebuild();
  void relist_movers();
  void check_copies() const;
  void refresh_ghosts(ListUpdate update);
  std::vector<std::uint8_t> listed_ghosts() const;
  std::vector<int> ranks_around(const std::array<int, 3>& cell) const;
  std::vector<int> holders(const std::array<int, 3>& cell) const;
  std::optional<std::vector<std::int32_t>> hand_over(const std::vector<std::int32_t>& leaving,
                                                     const std::vector<Halo::Handover>& handovers,
                                                     const Halo::RelistIn& got,
                                                     std::vector<std::uint8_t>& is_mover);
  bool follows_at_relist(std::size_t i) const;
  static bool next_cells(const std::array<int, 3>& a, const std::array<int, 3>& b);
  void balance(); // every balance.check_every steps: measure, maybe repartition and rebuild
  void compute_forces();
  std::string ownership_report(std::int64_t n) const; // collective

  Scene scene_;
  Comm comm_;
  MaterialTable materials_;
  AnyContactLaw law_;
  Decomposition dec_;
  Halo halo_;
  Balancer balancer_;
  BalanceSample last_sample_;
  std::int64_t balance_checks_ = 0;
  std::vector<RebalanceEvent> rebalance_events_;
  std::size_t migrated_ = 0; // particles this rank sent away at the last rebuild
  Particles p_;
  PairList pairs_;
  TouchingPairs touch_;
  WallList walls_;
  GatherList gather_;
  ContactStore store_;
  PairKernel kernel_ = PairKernel::Scalar;
  std::string kernel_note_;
  Feed feed_;
  ParticleId next_id_ = 0;
  std::int64_t expected_ = 0; // particles that should exist globally
  std::int64_t step_ = 0;
  std::int64_t pack_shortfall_ = 0;
  std::int64_t rebuilds_ = 0;
  std::int64_t list_insertions_ = 0; // feed events added to the lists without a rebuild
  std::int64_t relists_ = 0;
  std::int64_t copies_sent_ = 0;
  std::int64_t copies_dropped_ = 0; // copies left behind by movers, dropped at re-listings
  std::int64_t handovers_ = 0;      // particles this rank handed to another at re-listings
  std::int64_t handed_pair_ = 0, handed_wall_ = 0; // and their history records
  std::int64_t owners_learned_ = 0;
  bool relisting_ = true;
  bool listed_refresh_ = true;
  bool reselect_ghosts_ = true; // the lists changed since the halo's selection (on every rank)
  bool check_copies_ = false;
  // How far each particle here (owned and ghosts) may move from x_rebuild before its
  // candidates expire.
  std::vector<double> allow_;
  AllowanceRule allowance_;
  double max_allowance_ = 0;
  bool rebuild_pending_ = true;
  bool primed_ = false; // the initial forces were evaluated (prime_forces)
  double max_overlap_ratio_ = 0;
  std::int64_t pair_contacts_ = 0, wall_contacts_ = 0;
  PhaseTimers timers_;
};

// Applies a --pair-kernel choice: "auto" keeps the set-up's (SIMD where the CPU allows it),
// "scalar" forces the scalar pass, "simd" insists on the SIMD one (std::invalid_argument if
// this build or CPU has none). Prints the outcome to stdout when `log`.
void select_pair_kernel(Simulation& sim, const std::string& choice, bool log);

} // namespace segdem
