// [init] from: the particle state of a saved segdem file (a final state or snapshot written by
// write_snapshot, or a checkpoint) read into plain arrays for the Scene. HDF5 stays in io/; the
// engine only sees Scene::init.
#pragma once

#include "segdem/scene.hpp"

#include <stdexcept>
#include <string>

namespace segdem {

class InitStateError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Overlap with a wall beyond this fraction of the particle's diameter refuses the file.
inline constexpr double kInitWallTolerance = 0.05;

// Reads `path` (already resolved) for a scene whose species, domain and walls are set: species
// are matched by name, every particle is checked (validate_particle_state, then its radius
// against the deck's diameter and its overlap with every wall), and the file's SHA-256 taken.
// Throws InitStateError naming the file, the dataset or particle, and what was expected.
InitSpec read_init_state(const std::string& path, const Scene& scene);

// The deepest overlap of a sphere with a wall: wall_contact's overlap, or, for a sphere wholly
// behind a face (which wall_contact does not see), the distance it lies beyond contact.
// 0 when clear.
double wall_penetration(const WallShape& wall, const Vec3& x, double r);

} // namespace segdem
