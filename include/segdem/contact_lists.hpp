// The lists the force pass walks: candidate particle pairs and particle-wall contacts found at a
// neighbour rebuild, the contacts that touch in the current pass with their results, and the
// per-particle gather order that makes every force sum run in ascending partner id
// (design.md 2.3). Contact history itself lives in ContactStore. No MPI.
#pragma once

#include "segdem/contact/law_registry.hpp"
#include "segdem/types.hpp"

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

// The candidates that touch in this force pass (ascending candidate index) and their results;
// `slot` maps every candidate of that pass to its touching index t, or -1. The results of t are
// result[t + 1]; result[0] stays zero, so the gather reads it for a candidate that does not
// touch instead of branching (adding a zero leaves every sum bitwise as it is: a sum that starts
// at +0 is never -0, and x + (+-0) = x for every other x).
struct TouchingPairs {
  std::vector<std::int32_t> pair;
  std::vector<std::int32_t> slot;
  std::vector<PairResult> result{PairResult::zero()}; // (Eigen leaves {} uninitialised)
  std::size_t size() const { return pair.size(); }
  // Candidates appended since the pass (an insertion) have not touched yet.
  std::int32_t touching_index(std::int32_t k) const {
    return static_cast<std::size_t>(k) < slot.size() ? slot[static_cast<std::size_t>(k)] : -1;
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
