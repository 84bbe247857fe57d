// Handing particles to another owner at a re-listing (a mover that came into a neighbouring
// rank's cell): the slots are reordered so that owned particles stay in [0, n_owned), and the
// lists that index slots follow. The owned particles that stay keep their order (so the
// candidates stay in ascending lower slot); those that arrive come after them, in id order;
// the ghosts that stay keep their order, and the particles that left follow them as ghosts, in
// id order; the copies no longer needed here are removed. The particles that change sides or
// go hold no candidates at this point (they are movers, whose candidates were dropped). No MPI.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/particles.hpp"

#include <cstdint>
#include <vector>

namespace segdem {

struct SlotOrder {
  std::vector<std::size_t> old_of_new;  // new slot k holds old slot old_of_new[k]
  std::vector<std::int32_t> new_of_old; // and old slot s is now new_of_old[s] (-1: removed)
  std::size_t n_owned = 0;              // after the reorder
  std::size_t old_size = 0, old_n_owned = 0;
  // Nothing moves (a rank that only learned of new owners elsewhere).
  bool identity() const;
};

// `leaving`: owned slots handed to another rank; `arriving`: ghost slots handed to this one;
// `removed`: ghost slots whose copy is dropped.
SlotOrder handover_order(const Particles& p, const std::vector<std::int32_t>& leaving,
                         const std::vector<std::int32_t>& arriving,
                         const std::vector<std::int32_t>& removed);

// Applies the order to the particles (every registered field, the removed ones gone) and
// n_owned.
void reorder_particles(const SlotOrder& order, Particles& p);
// Any per-slot array (allowances, mover flags).
template <class T>
void reorder_by_slot(const SlotOrder& order, std::vector<T>& v) {
  std::vector<T> out(order.old_of_new.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = v[order.old_of_new[k]];
  v = std::move(out);
}
// The candidates' slots (candidate indices stay as they are).
void renumber_pairs(const SlotOrder& order, PairList& pairs);
// The gather rows by owned slot; the rows of the leaving particles must be empty (a logic
// error otherwise), the arriving ones get empty rows.
void reorder_gather_rows(const SlotOrder& order, GatherList& gather);
// The wall candidates' rows by owned slot: the leaving particles' rows go (their history
// travels with them), the arriving ones get empty rows. Returns the old index of each
// candidate of the new list.
std::vector<std::int32_t> reorder_wall_rows(const SlotOrder& order, WallList& walls);

} // namespace segdem
