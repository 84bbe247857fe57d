// The lists the force pass walks: candidate particle pairs and particle-wall contacts found at a
// neighbour rebuild, the contacts that touch in the current pass with their results, and the
// per-particle gather order that makes every force sum run in ascending partner id
// (design.md 2.3). Contact history itself lives in ContactStore. No MPI.
#pragma once

#include "segdem/contact/law_registry.hpp"
#include "segdem/types.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace segdem {

// Makes room for n elements; when it must grow, by an eighth beyond n, not the doubling of
// push_back or resize: the lists grow a little at a time (feed events, re-listings, a pass with
// a few more contacts than the last), and their capacity is what the memory figure counts.
template <class V>
void reserve_gently(V& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 8);
}

// Contact history as it travels with a particle (migration, insertion, checkpoints): the state
// of the contact (owner, partner), partner < 0 meaning wall -(partner + 1), with `element` the
// part of that wall (0 for the analytic walls; a triangle of a mesh later). Values are in the
// canonical orientation (as seen from the lower id), so both owners of a cross-rank pair hold
// identical bits.
struct HistoryRecord {
  ParticleId owner;
  ParticleId partner;
  std::int32_t element;
  double value[kMaxHistory];
};

inline ParticleId wall_partner(int wall) {
  return -static_cast<ParticleId>(wall) - 1;
}

// The records of the owned particles, grouped by slot: particle i's are [offset[i], offset[i+1]).
struct ParticleRecords {
  std::vector<std::int32_t> offset{0};
  std::vector<HistoryRecord> records;
  void clear() {
    offset.assign(1, 0);
    records.clear();
  }
  // Appends a particle without records.
  void add_empty() { offset.push_back(offset.back()); }
};

// Candidate pairs (a, b) with id[a] < id[b] and at least one of them owned, found at a rebuild.
// The first `by_lower_slot` of them are in ascending min(a, b), so that a force pass can finish
// a block of particles (every contact of theirs evaluated) and gather it while its results are
// still in cache; the ones an insertion appends come after.
struct PairList {
  std::vector<std::int32_t> a, b;
  std::vector<std::uint8_t> type; // species pair: species[a] * n_species + species[b]
  std::size_t by_lower_slot = 0;
  std::size_t size() const { return a.size(); }
  void clear() {
    a.clear();
    b.clear();
    type.clear();
    by_lower_slot = 0;
  }
  // Appends a candidate after the ordered ones (an insertion or a re-listing).
  void push(std::int32_t lo_id_slot, std::int32_t hi_id_slot, std::uint8_t species_pair) {
    reserve_gently(a, a.size() + 1);
    reserve_gently(b, b.size() + 1);
    reserve_gently(type, type.size() + 1);
    a.push_back(lo_id_slot);
    b.push_back(hi_id_slot);
    type.push_back(species_pair);
  }
};

// The results of one touching pair: the force on a (b receives -force_a) and the torque on
// each, torque[0] on a and torque[1] on b. One record, so the gather reads one cache line or two.
struct PairResult {
  Vec3 force_a;
  std::array<Vec3, 2> torque;
  static PairResult zero() { return {Vec3::Zero(), {Vec3::Zero(), Vec3::Zero()}}; }
};
static_assert(sizeof(PairResult) == 9 * sizeof(double), "PairResult must be nine packed doubles");

// The force pass works in blocks of kPairBlock owned particles by slot (force_pass.hpp); a
// pair belongs to the block of its lower slot.
inline constexpr std::size_t kPairBlock = 256;
// A pair's results are read by the gathers of its two ends' blocks. In the cell order nearly
// every pair has its other end a ghost or an owned particle less than kResultWindow blocks
// later (98 % of them on the settled bed): such a "near" pair is read for the last time by the
// gather of block B + kResultWindow - 1 at the latest, B its own block. So results are held in
// a ring that the pass reuses, not one record per touching pair for the whole pass.
inline constexpr std::size_t kResultWindow = 12;

// The candidates that touch in this force pass (in pass order: the appended tail, then the
// blocks) and where their results are. `slot` maps every candidate of the pass to its
// result's index in `result`, or 0 if it does not touch: result[0] stays zero, so the gather
// reads it instead of branching (adding a zero leaves every sum bitwise as it is: a sum that
// starts at +0 is never -0, and x + (+-0) = x for every other x).
// `result` is [0] zero, then the ring of `ring_size` records, then the overflow, kept for the
// whole pass. Block B writes its near pairs' results into the ring after those of block B - 1,
// over blocks B - kResultWindow and before; the tail's, the far pairs' and whatever finds the
// ring full go to the overflow. The ring is sized from the last pass, so nothing depends on
// the sizing but memory.
struct TouchingPairs {
  std::vector<std::int32_t> pair;
  std::vector<std::int32_t> slot;
  std::vector<PairResult> result{PairResult::zero()}; // (Eigen leaves {} uninitialised)
  std::size_t ring_size = 0;
  std::size_t ring_next = 0;                // the next ring record, 0 .. ring_size - 1
  std::size_t ring_written = 0;             // ring records written in this pass
  std::vector<std::size_t> block_start;     // ring_written when each block began
  std::vector<std::size_t> block_near;      // near touching pairs of each block
  std::size_t overflow_end = 1;             // next free overflow record
  std::size_t ring_limit = ~std::size_t{0}; // the most records the ring may get (tests)
  bool ring_without_margin = false;         // (tests) exactly the most of the last pass
  std::size_t size() const { return pair.size(); }
  std::size_t overflow_first() const { return 1 + ring_size; }
  // Sizes the ring from the last pass (the most near results of kResultWindow blocks in a
  // row) and empties the overflow. Gives back the memory of a pass that needed much more (the
  // first has no ring yet; a bed that lost contacts).
  void begin_pass(std::size_t n_candidates, std::size_t n_owned) {
    pair.clear();
    reserve_gently(slot, n_candidates);
    slot.resize(n_candidates);
    const std::size_t overflow_used = overflow_end - overflow_first();
    std::size_t most = 0, sum = 0;
    for (std::size_t b = 0; b < block_near.size(); ++b) {
      sum += block_near[b] - (b >= kResultWindow ? block_near[b - kResultWindow] : 0);
      most = std::max(most, sum);
    }
    ring_size = std::min(ring_limit, ring_without_margin ? most : most + most / 8 + 16);
    ring_next = ring_written = 0;
    const std::size_t n_blocks = (n_owned + kPairBlock - 1) / kPairBlock;
    block_start.assign(n_blocks, 0);
    block_near.assign(n_blocks, 0);
    overflow_end = overflow_first();
    const std::size_t expected = overflow_end + overflow_used + overflow_used / 8;
    if (result.capacity() > expected + expected / 4 + 64) {
      std::vector<PairResult>().swap(result);
      result.reserve(expected);
    }
    if (result.size() < overflow_end) {
      reserve_gently(result, overflow_end);
      result.resize(overflow_end);
    }
    result[0] = PairResult::zero();
  }
  // The candidates are gone (their slots change): the touching list goes with them, the ring's
  // size and the results' memory stay for the next pass.
  void forget_candidates() {
    pair.clear();
    slot.clear();
  }
  // Room for the overflow records placed so far.
  void make_room() {
    if (result.size() < overflow_end) {
      reserve_gently(result, overflow_end);
      result.resize(overflow_end);
    }
  }
};

// Candidate (particle, wall, element) contacts, grouped by owned particle in (wall, element)
// order, with this pass's results by candidate.
struct WallList {
  std::vector<std::int32_t> particle;
  std::vector<std::int32_t> wall;
  std::vector<std::int32_t> element;
  std::vector<std::int32_t> offset{0}; // CSR by owned particle: [offset[i], offset[i+1])
  std::vector<std::int32_t> touching;  // candidates touching in this pass, ascending
  std::vector<std::int32_t> slot;      // per candidate: index into `touching`, -1 if not
  std::vector<Vec3> normal;            // by touching index: contact normal and overlap
  std::vector<double> overlap;
  std::vector<Vec3> force, torque; // by touching index
  std::size_t size() const { return particle.size(); }
};

// For each owned particle, its candidate pairs in ascending partner id, made when the candidate
// list is (at a rebuild, extended at an insertion), so that a force pass only skips the
// candidates that do not touch. An entry is 2 * k + side (k the candidate index), side 1 when
// the particle is the pair's `a` (it receives +F), 0 when it is `b` (-F).
struct GatherList {
  std::vector<std::int32_t> offset{0}; // n_owned + 1
  std::vector<std::int32_t> entry;
  static std::int32_t candidate_of(std::int32_t e) { return e >> 1; }
  static bool is_a(std::int32_t e) { return (e & 1) != 0; }
};

} // namespace segdem
