// ContactStore: the one home of contact history. It owns the history of the contacts that touch
// (a slot per pair contact for as long as it lasts; the walls' compact, in touching order),
// carries it across neighbour rebuilds, re-listings, insertions and migration by partner id,
// zeroes it when a contact begins, and hands out the per-particle records that migration and
// checkpoints move.
// History never depends on where a particle sits in memory, so results stay bitwise identical
// on any number of ranks. No MPI.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/particles.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem {

class ContactStore {
public:
  explicit ContactStore(int width = 0) : width_(width) {
    if (width < 0 || width > kMaxHistory) // records and the copies hold kMaxHistory at most
      throw std::invalid_argument("ContactStore: history width " + std::to_string(width) +
                                  " outside 0.." + std::to_string(kMaxHistory));
  }
  int width() const { return width_; }

  // --- the force pass ---------------------------------------------------------------------
  // A candidate pair keeps one history slot while it touches, so a pass moves no history:
  // pair_slot(k) >= 0 exactly when candidate k touched in the last pass. The pass (force_pass.hpp)
  // calls pair_begins(k) when k begins to touch (a zeroed slot: a contact that begins has no
  // history) and pair_ends(k) when it ends (its slot is freed). Both are rare, a contact lasts
  // many passes. Candidates found at a rebuild get slots in candidate order (attach).
  std::int32_t pair_slot(std::size_t k) const { return pair_slot_[k]; }
  const std::int32_t* pair_slots() const { return pair_slot_.data(); }
  void pair_begins(std::size_t k);
  void pair_ends(std::size_t k);
  // The history of slot s at [s * width(), + width()).
  double* pair_history() { return pair_hist_.data(); }
  // The history of candidate k, which touches.
  double* pair_history_of(std::size_t k) {
    return &pair_hist_[static_cast<std::size_t>(pair_slot_[k]) * static_cast<std::size_t>(width_)];
  }
  // Walls in one piece: the candidates touching in this pass, as for the pairs.
  void select_walls(const std::vector<std::int32_t>& touching);
  // History of touching wall contact t of the last pass (width() doubles).
  double* wall_history(std::size_t t) { return &wall_hist_[t * width_]; }

  // --- rebuilds, insertions, migration, checkpoints -----------------------------------------
  // Takes the history out of the lists into per-particle records (once: a second call before
  // the next attach() keeps the first). Call before the particle slots change.
  void stash(const Particles& p, const PairList& pairs, const GatherList& gather,
             const WallList& walls);
  // The stashed records, aligned with the owned slots, each particle's pair records in ascending
  // partner id (attach() relies on it); migration and sorting move them along in that order.
  ParticleRecords& stashed() { return stash_; }
  // Replaces the stash by checkpoint records (any order; those not owned here are dropped).
  void stash_records(const Particles& p, const std::vector<HistoryRecord>& records);
  // Gives the new candidate lists of a rebuild the stashed history by partner id and empties
  // the stash. Candidates without a record start from zero.
  // `gather` is the gather list of the new `pairs`.
  void attach(const Particles& p, const PairList& pairs, const GatherList& gather,
              const WallList& walls);
  // New candidates appended to the lists (incremental insertion): they start without history.
  void grow(std::size_t n_pairs, std::size_t n_walls) {
    reserve_gently(pair_slot_, n_pairs);
    reserve_gently(wall_slot_, n_walls);
    pair_slot_.resize(n_pairs, -1);
    wall_slot_.resize(n_walls, -1);
  }
  // Re-listing the movers (relist.hpp), around the change of the candidate list: before it,
  // begin_relist() moves each kept candidate's history to its new index (new_of_old) and sets
  // the history of the removed ones aside under their ids; after the movers' candidates were
  // appended from `first_new` on, end_relist() gives each of them the history set aside under
  // its ids, and the walls theirs through the new wall list's old index (-1: new).
  void begin_relist(const Particles& p, const PairList& pairs,
                    const std::vector<std::int32_t>& new_of_old);
  // Between the two, take_set_aside() adds the history of particles handed to this rank by
  // another (handover.hpp): the pair records this rank did not hold itself, and the walls'.
  void take_set_aside(const std::vector<HistoryRecord>& received);
  void end_relist(const Particles& p, const PairList& pairs, std::size_t first_new,
                  const WallList& walls, const std::vector<std::int32_t>& wall_old_of_new);
  // The records of the given owned slots, grouped in their order (a handover sends them).
  ParticleRecords records_of(const Particles& p, const PairList& pairs, const GatherList& gather,
                             const WallList& walls, const std::vector<std::int32_t>& slots) const;
  // Every touching contact's record, one per owned member (for checkpoints).
  std::vector<HistoryRecord> records(const Particles& p, const PairList& pairs,
                                     const GatherList& gather, const WallList& walls) const;

  std::size_t bytes() const;

private:
  ParticleRecords collect(const Particles& p, const PairList& pairs, const GatherList& gather,
                          const WallList& walls) const;
  // A history slot of pair_hist_ for a contact: a freed one, or one more.
  std::int32_t new_pair_slot();
  void append_records(const Particles& p, const PairList& pairs, const GatherList& gather,
                      const WallList& walls, std::size_t i, std::vector<HistoryRecord>& out) const;
  // Gives the held pair slots anew in candidate order, so that the pass reads the history in
  // the order it walks the candidates (attach() hands slots out in gather order, and a contact
  // that begins takes a freed slot anywhere). Frees every slot no candidate holds.
  void order_pair_slots();
  // Walls: new touching [t0, t1) get their history from `hist` into `spare`.
  static void carry(int width, const std::vector<std::int32_t>& touching, std::size_t t0,
                    std::size_t t1, const std::vector<std::int32_t>& slot,
                    const std::vector<double>& hist, std::vector<double>& spare);
  // The slots of the new touching set; `spare` becomes the history.
  static void finish(const std::vector<std::int32_t>& touching, std::vector<std::int32_t>& slot,
                     std::vector<std::int32_t>& holders, std::vector<double>& hist,
                     std::vector<double>& spare);

  int width_;
  // Per candidate: where its history is in *_hist_, or -1 (none, i.e. zero).
  std::vector<std::int32_t> pair_slot_, wall_slot_;
  std::vector<std::int32_t> pair_free_; // slots of pair_hist_ no contact holds
  // The wall candidates that hold history now (so the next pass can clear their slots).
  std::vector<std::int32_t> wall_holders_;
  std::vector<double> pair_hist_, wall_hist_, wall_spare_;
  ParticleRecords stash_;
  bool stashed_ = false;
  struct SetAside {
    ParticleId a, b;   // the pair's ids, a < b
    std::int32_t slot; // its history in pair_hist_
  };
  std::vector<SetAside> set_aside_;           // between begin_relist() and end_relist()
  std::vector<HistoryRecord> wall_set_aside_; // handed over with their particles, sorted
};

} // namespace segdem
