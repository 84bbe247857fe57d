// The lists the force pass walks: particle pairs and particle-wall candidates found at a
// neighbour rebuild, their contact history, and the per-particle gather order that makes every
// force sum run in ascending partner id (design.md 2.3). No MPI.
#pragma once

#include "segdem/types.hpp"

#include <cstdint>
#include <vector>

namespace segdem {

inline constexpr int kMaxHistory = 3;

// Contact history as it lives with a particle between rebuilds and travels when it migrates:
// the state of the contact (owner, partner), partner < 0 meaning wall -(partner + 1). Values are
// stored in the canonical orientation (as seen from the lower id), so both owners of a
// cross-rank pair hold identical bits.
struct HistoryRecord {
  ParticleId owner;
  ParticleId partner;
  double value[kMaxHistory];
};

inline ParticleId wall_partner(int wall) {
  return -static_cast<ParticleId>(wall) - 1;
}

// Candidate pairs (a, b) with id[a] < id[b] and at least one of them owned. Only a few
// candidates touch, so results are stored compactly: slot[k] indexes them (-1: not touching).
struct PairList {
  std::vector<std::int32_t> a, b;
  std::vector<std::uint8_t> type; // species pair: species[a] * n_species + species[b]
  std::vector<double> history;    // history_stride doubles per pair
  // Where pair k's result is; kNoHistory when it does not touch and its history is zero,
  // kRestored when it got history at the rebuild and the next pass has not looked at it yet.
  static constexpr std::int32_t kNoHistory = -1, kRestored = -2;
  std::vector<std::int32_t> slot;
  std::vector<Vec3> force_a, torque_a, torque_b; // results of the touching pairs, by slot
  int history_stride = 0;
  std::size_t size() const { return a.size(); }
  bool touching(std::size_t k) const { return slot[k] >= 0; }
  void clear();
  void resize(std::size_t n);
};

// Candidate (particle, wall) contacts, grouped by owned particle in wall order.
struct WallList {
  std::vector<std::int32_t> particle;
  std::vector<std::int32_t> wall;
  std::vector<double> history;
  std::vector<std::uint8_t> touching;
  std::vector<Vec3> force, torque;
  std::vector<std::int32_t> offset; // CSR by owned particle: entries [offset[i], offset[i+1])
  int history_stride = 0;
  std::size_t size() const { return particle.size(); }
};

// For each owned particle, its pairs in ascending partner id. An entry is 2 * pair + side,
// side 1 when the particle is the pair's `a` (it receives +F), 0 when it is `b` (-F).
struct GatherList {
  std::vector<std::int32_t> offset; // n_owned + 1
  std::vector<std::int32_t> entry;
  static std::int32_t pair_of(std::int32_t e) { return e >> 1; }
  static bool is_a(std::int32_t e) { return (e & 1) != 0; }
};

} // namespace segdem
