// Migration: at a neighbour rebuild, owned particles whose cell has another owner move there
// with their full state and contact history. Also the loss checks of that moment: a particle
// outside the domain, or one that crossed more than one cell since the last rebuild, stops the
// run with an error naming it.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace segdem {

// Thrown on every rank when any rank found a lost particle; what() holds that rank's findings
// (empty on ranks that found nothing).
class LostParticleError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Checks every owned particle (collectively) and throws LostParticleError on all ranks if one is
// lost. `dt` and `step` only make the message useful.
void check_particles(const Comm& comm, const CellGrid& grid, const Particles& p, std::int64_t step,
                     double dt, double skin);

// Sends owned particles whose cell has another owner (and their records, aligned with the
// owned slots) to that owner; the others keep their slots. Ghosts must have been dropped.
// Returns the number of particles this rank sent away.
std::size_t migrate(const Comm& comm, const Decomposition& dec, Particles& p,
                    ParticleRecords& records);

} // namespace segdem
