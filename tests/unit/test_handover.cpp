// The slot reorder of a handover (handover.hpp): owned particles stay in [0, n_owned) with the
// ones that stay in their order and the arrivals after them in id order; ghosts that stay keep
// their order, the particles that left follow in id order, the dropped copies are gone; every
// list that indexes slots still names the same particles (checked by id), the candidates stay
// in ascending lower slot, and what must be empty at that point is checked.
#include "segdem/handover.hpp"

#include <gtest/gtest.h>
#include <stdexcept>
#include <vector>

using namespace segdem;

namespace {

// Owned slots 0..5, ghosts 6..9; ids unrelated to slots; x.x() = 100 * id marks each particle.
Particles ten() {
  Particles p;
  const ParticleId ids[10] = {40, 12, 33, 7, 90, 61, 25, 80, 15, 52};
  for (ParticleId id : ids)
    p.push_back(id, 0, 1e-3, 1e-6, Vec3(100.0 * static_cast<double>(id), 0, 0), Vec3::Zero(),
                Vec3::Zero());
  p.n_owned = 6;
  return p;
}

const std::vector<std::int32_t> kLeaving = {4, 1};  // ids 90, 12
const std::vector<std::int32_t> kArriving = {8, 7}; // ids 15, 80
const std::vector<std::int32_t> kRemoved = {9};     // id 52

TEST(Handover, SlotsKeepOrderWithArrivalsAndDeparturesInIdOrder) {
  Particles p = ten();
  const SlotOrder o = handover_order(p, kLeaving, kArriving, kRemoved);
  EXPECT_EQ(o.n_owned, 6u);
  reorder_particles(o, p);
  const std::vector<ParticleId> want = {40, 33, 7, 61, 15, 80, 25, 12, 90};
  ASSERT_EQ(p.size(), want.size());
  EXPECT_EQ(p.n_owned, 6u);
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(p.id[k], want[k]) << "slot " << k;
    EXPECT_EQ(p.x[k].x(), 100.0 * static_cast<double>(want[k])) << "the fields move together";
  }
  EXPECT_EQ(o.new_of_old[9], -1) << "the dropped copy is gone";
  EXPECT_FALSE(o.identity());
  EXPECT_TRUE(handover_order(ten(), {}, {}, {}).identity());
  // The same slots in the same order, yet not nothing: one more owned, or one fewer ghost.
  EXPECT_FALSE(handover_order(ten(), {}, {6}, {}).identity()) << "the first ghost arrives";
  EXPECT_FALSE(handover_order(ten(), {}, {}, {9}).identity()) << "the last ghost goes";
}

TEST(Handover, CandidatesNameTheSameParticlesInAscendingLowerSlot) {
  Particles p = ten();
  const Particles before = p;
  PairList pairs; // between particles that stay, in ascending lower slot; then a tail pair
  pairs.push(0, 2, 0);
  pairs.push(2, 6, 0);
  pairs.push(3, 5, 0);
  pairs.push(5, 6, 0);
  pairs.by_lower_slot = 4;
  pairs.push(3, 0, 0);
  const SlotOrder o = handover_order(p, kLeaving, kArriving, kRemoved);
  reorder_particles(o, p);
  renumber_pairs(o, pairs);
  const std::int32_t old_a[] = {0, 2, 3, 5, 3}, old_b[] = {2, 6, 5, 6, 0};
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(p.id[static_cast<std::size_t>(pairs.a[k])],
              before.id[static_cast<std::size_t>(old_a[k])]);
    EXPECT_EQ(p.id[static_cast<std::size_t>(pairs.b[k])],
              before.id[static_cast<std::size_t>(old_b[k])]);
  }
  for (std::size_t k = 1; k < pairs.by_lower_slot; ++k)
    EXPECT_LE(std::min(pairs.a[k - 1], pairs.b[k - 1]), std::min(pairs.a[k], pairs.b[k]));
  PairList stale;
  stale.push(0, 9, 0); // a candidate of the dropped copy: its candidates should have gone
  EXPECT_THROW(renumber_pairs(o, stale), std::logic_error);
}

TEST(Handover, GatherRowsFollowTheOwnedSlots) {
  const Particles p = ten();
  GatherList g; // rows of owned slots 0..5 with 1, 0, 2, 1, 0, 3 entries (1 and 4 leave)
  g.offset = {0, 1, 1, 3, 4, 4, 7};
  g.entry = {10, 20, 21, 30, 40, 41, 42};
  const SlotOrder o = handover_order(p, kLeaving, kArriving, kRemoved);
  GatherList moved = g;
  reorder_gather_rows(o, moved);
  // New owned slots: old 0, 2, 3, 5, then the two arrivals with empty rows.
  EXPECT_EQ(moved.offset, (std::vector<std::int32_t>{0, 1, 3, 4, 7, 7, 7}));
  EXPECT_EQ(moved.entry, g.entry);
  GatherList bad = g;
  bad.offset = {0, 1, 2, 3, 4, 4, 7}; // slot 1, which leaves, still has an entry
  EXPECT_THROW(reorder_gather_rows(o, bad), std::logic_error);
}

TEST(Handover, WallRowsOfTheParticlesThatLeaveGo) {
  const Particles p = ten();
  WallList w; // slot 0: walls 0, 1; slot 1 (leaves): wall 0; slot 4 (leaves): wall 2; slot 5: 1
  w.particle = {0, 0, 1, 4, 5};
  w.wall = {0, 1, 0, 2, 1};
  w.element = {0, 0, 0, 0, 0};
  w.offset = {0, 2, 3, 3, 3, 4, 5};
  const SlotOrder o = handover_order(p, kLeaving, kArriving, kRemoved);
  const std::vector<std::int32_t> old_of_new = reorder_wall_rows(o, w);
  EXPECT_EQ(old_of_new, (std::vector<std::int32_t>{0, 1, 4}));
  EXPECT_EQ(w.particle, (std::vector<std::int32_t>{0, 0, 3}));
  EXPECT_EQ(w.wall, (std::vector<std::int32_t>{0, 1, 1}));
  EXPECT_EQ(w.offset, (std::vector<std::int32_t>{0, 2, 2, 2, 3, 3, 3}));
  EXPECT_EQ(w.slot, (std::vector<std::int32_t>{-1, -1, -1}));
}

} // namespace
