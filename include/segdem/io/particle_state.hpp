// One validation for particle state read back from a file: a checkpoint (--resume), a snapshot or
// final state ([init] from), so a damaged or foreign file is refused with the file, the dataset
// and the first bad row named, before the engine relies on it (an out-of-range species index
// would index past the material tables; a NaN or out-of-domain position would only surface later
// as a "lost particle").
#pragma once

#include "segdem/types.hpp"

#include <cstddef>
#include <optional>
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

// The pieces of validate_particle_state, for a check split over blocks of rows (a parallel
// resume checks each rank's block and agrees on the first bad row of the file).
struct StateProblem {
  std::size_t row = 0; // in the file
  ParticleId id = 0;
  std::string dataset; // "species", "position", ...
  std::string what;
  std::size_t bad_rows = 1; // rows with a problem of this kind, this one included
};
// The first row with a problem other than a duplicate id (the per-row checks above), with the
// number of such rows; rows are numbered from first_row (the block's first row in the file).
std::optional<StateProblem> first_row_problem(const ParticleStateView& state,
                                              const ParticleStateLimits& limits,
                                              std::size_t first_row = 0);
// The first row (in file order) whose id an earlier row has; what names that earlier row.
StateProblem duplicate_id_problem(std::size_t row, ParticleId id, std::size_t earlier_row,
                                  std::size_t bad_rows);
// "'file' group/dataset row R (id I): what (and k more bad rows)", as validate_particle_state
// throws it.
std::string state_problem_message(const std::string& file, const std::string& group,
                                  const StateProblem& problem);

} // namespace segdem
