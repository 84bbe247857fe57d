// Ghost halo: copies of particles owned elsewhere that lie in cells touching this rank's cells.
// The exchange plan is built at each neighbour rebuild and reused by the per-step refresh, which
// ships only the fields the active contact law reads. Messages go only to neighbouring ranks.
#pragma once

#include "segdem/contact/ghost_fields.hpp"
#include "segdem/contact_lists.hpp"
#include "segdem/handover.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace segdem {

class Halo {
public:
  Halo() = default;
  Halo(const Decomposition& decomposition, int rank, GhostFields fields);

  // Drops the old ghosts and receives the new ones (full particle data), building the plan.
  // A new cell -> rank map (another version) recomputes the neighbour ranks first: a rank
  // that was not a neighbour before may be one now, and the buffers are indexed by that list.
  void rebuild(const Comm& comm, const Decomposition& decomposition, Particles& p);
  // Refreshes the ghosts' moving fields through the current plan: every copy.
  void refresh(const Comm& comm, Particles& p);
  // Most copies are in no candidate pair: they sit in a whole cell layer around this rank's
  // cells, while a pair reaches only r_a + r_b + allowances into it (a third of the bench
  // stream's copies are listed). After a list update the receivers tell the owners which copies
  // their lists read (`listed`, by slot here, ghosts only looked at); refresh_listed() then ships
  // only those. Any change to the plan ends the selection (selected() is false until the next
  // select). Collective over the neighbouring ranks, like the refresh.
  void select(const Comm& comm, Particles& p, const std::vector<std::uint8_t>& listed);
  void refresh_listed(const Comm& comm, Particles& p);
  bool selected() const { return selected_; }
  // Tests: select() sets the unlisted copies' refreshed fields to NaN (the contact count to
  // -1), so that a step that reads one without a full refresh first shows in its results.
  void set_poison_unlisted(bool on) { poison_unlisted_ = on; }
  bool poisons_unlisted() const { return poison_unlisted_; }

  // Incremental insertion (every rank inserts the same new particles): the ghost slots move
  // up by k when k owned particles are put before them; a new owned particle is sent to
  // `rank` from now on; a new ghost from `rank` sits in `slot`. Both sides add in the same
  // (insertion) order, so the refresh plan stays matched.
  void shift_ghosts(std::int32_t k);
  void add_send(int rank, std::int32_t slot);
  void add_recv(int rank, std::int32_t slot);

  // A re-listing, where each owner decides for its particles: tells every copy of an owned
  // particle flagged in `relisted` (by owned slot) that it takes a new reference position, and
  // sends each (rank, owned slot) of `copies`, a particle that came next to a rank without its
  // copy, its full ghost record; the copies other ranks send here are appended as ghosts at
  // the end of p and join the refresh plan. Each (rank, owned slot) of `drops`, a particle
  // that left the neighbourhood of that rank, has its copy there dropped (it leaves the plan
  // at both ends; the receiver's ghost goes when the slots are reordered). A flagged particle in
  // `handovers` goes to the rank
  // that owns its new cell, which holds a copy of it: that copy gets the full state and
  // the history records (`handover_records`, grouped by handover), and the other copies learn
  // their new owner. Collective over the neighbouring ranks.
  struct Handover {
    std::int32_t slot; // owned here
    int to;            // the new owner
  };
  struct RelistIn {
    // Every ghost its owner flagged (re-listed, handed here, handed on, or dropped), then the
    // new ghosts: all take a new reference position or go.
    std::vector<std::int32_t> flagged;
    std::vector<std::int32_t> arrivals; // ghost slots handed to this rank, full state unpacked
    std::vector<HistoryRecord> records; // the arrivals' contact history
    std::vector<std::pair<std::int32_t, int>> new_owner; // ghosts handed on elsewhere: slot, rank
    std::vector<std::int32_t> dropped; // ghost slots whose copy is no longer needed here
  };
  RelistIn relist_exchange(const Comm& comm, Particles& p,
                           const std::vector<std::uint8_t>& relisted,
                           const std::vector<std::pair<int, std::int32_t>>& copies,
                           const std::vector<std::pair<int, std::int32_t>>& drops,
                           const std::vector<Handover>& handovers,
                           const ParticleRecords& handover_records);
  // After a handover reordered the slots (handover.hpp, `p` already in the new order, the
  // dropped copies gone): the plan follows. `now_ghost`: new slots of the ghosts with a new owner
  // (those that left here and those handed on elsewhere); `now_owned`: new slots of the arrivals
  // with the ranks they are sent to from now on. Both ends of each link add in id order.
  void reassign(const SlotOrder& order, const Particles& p,
                const std::vector<std::pair<std::int32_t, int>>& now_ghost,
                const std::vector<std::pair<std::int32_t, std::vector<int>>>& now_owned);
  // Collective (every rank): each link's two ends agree on its number of copies (and with
  // `ids`, on which particle each copy is), or every rank throws a std::logic_error naming the
  // first bad link (a refresh would read past the message, or fill the wrong ghost).
  void check_plan(const Comm& comm, const Particles& p, bool ids) const;

  std::size_t ghosts_received() const;
  std::size_t copies_sent() const;
  const std::vector<int>& neighbor_ranks() const { return ranks_; }

private:
  std::size_t neighbor_index(int rank) const; // into ranks_; throws for a rank not in it
  void refresh_through(const Comm& comm, Particles& p,
                       const std::vector<std::vector<std::int32_t>>& send,
                       const std::vector<std::vector<std::int32_t>>& recv);
  int rank_ = 0;
  std::int64_t map_version_ = 0;                      // of the map ranks_ was derived from
  std::vector<int> ranks_;                            // neighbouring ranks, ascending
  std::vector<std::vector<std::int32_t>> send_;       // per neighbour: owned slots to copy
  std::vector<std::vector<std::int32_t>> recv_slots_; // per neighbour: where its ghosts sit
  // The selection: per neighbour, the owned slots whose copies there are listed, and the
  // ghost slots here that are (subsets of send_ and recv_slots_, in their order).
  std::vector<std::vector<std::int32_t>> send_listed_, recv_listed_;
  bool selected_ = false;
  bool poison_unlisted_ = false;
  GhostFields fields_;
  std::vector<std::vector<double>> out_, in_; // refresh buffers, kept to avoid per-step allocation
};

} // namespace segdem
