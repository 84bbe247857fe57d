// One validation for particle state read back from a file: a checkpoint (--resume), a snapshot or
// final state ([init] from), so a damaged or foreign file is refused with the file, the dataset
// and the first bad row named, before the engine relies on it (an out-of-range species index
// would index past the material tables; a NaN or out-of-domain position would only surface later
// as a "lost particle").
#pragma once

#include "segdem/types.hpp"

#include <span>
#include <stdexcept>
#include <string>

namespace segdem {

class ParticleStateError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// The columns of one particle table as read from a file, row k = particle k. Optional columns
// (radius, mass, inertia, contacts) are checked only when not empty.
struct ParticleStateView {
  std::string file;  // path, for messages
  std::string group; // HDF5 group holding the datasets: "/particles" or "/particles/all"
  std::span<const ParticleId> id;
  std::span<const SpeciesIndex> species;
  std::span<const Vec3> position, velocity, omega;
  std::span<const double> radius, mass, inertia; // > 0 and finite
  std::span<const int> contacts;                 // >= 0
};

// What the state must fit: species indices 0 .. n_species-1, positions in [lo, hi).
struct ParticleStateLimits {
  int n_species = 0;
  Vec3 domain_lo = Vec3::Zero();
  Vec3 domain_hi = Vec3::Zero();
  std::string species_source; // "the deck has 2 species", for messages
};

// Checks every row: ids >= 0 and unique, species in range, finite position / velocity / spin
// (and the optional columns), position inside the domain. Throws ParticleStateError naming the
// file, the dataset and the first bad row ("'run/checkpoint_a.h5' /particles/species row 17
// (id 42): species index 7, expected 0 .. 1 (the deck has 2 species)"), plus how many rows
// share that problem.
void validate_particle_state(const ParticleStateView& state, const ParticleStateLimits& limits);

} // namespace segdem
