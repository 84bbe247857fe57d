// A run must never go on (or write "final" results) with NaN or infinite numbers in its state:
// comparisons with NaN are false, so nothing downstream notices them. find_non_finite() scans the
// owned particles' position, velocity, spin, force and torque and agrees on the result across
// ranks; the run loop calls it every few steps and before every write.
#pragma once

#include "segdem/parallel/comm.hpp"
#include "segdem/particles.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem {

// The first particle (lowest id over all ranks) with a non-finite value, as every rank sees it.
struct NonFiniteParticle {
  ParticleId id = 0;
  SpeciesIndex species = 0;
  int rank = 0;              // its owner
  const char* field = "";    // "position", "velocity", "omega", "force" or "torque"
  Vec3 value = Vec3::Zero(); // that field
  std::int64_t count = 0;    // particles with any non-finite value, over all ranks
};

// Collective: every rank must call it at the same step. Owned particles only.
std::optional<NonFiniteParticle> find_non_finite(const Particles& p, const Comm& comm);

// "particle 7 (species 'small', rank 1): non-finite velocity [nan, nan, nan]; 2 particles
// have non-finite values"
std::string describe(const NonFiniteParticle& bad, const std::vector<std::string>& species_names);

// Thrown (on every rank) when the state is not finite; what() is the user-facing message.
class NonFiniteStateError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace segdem
