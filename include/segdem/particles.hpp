// Structure-of-arrays particle store. Owned particles occupy [0, n_owned); ghosts (copies of
// particles owned by other ranks) follow in [n_owned, size()). No MPI here.
// Every std::vector member has a line in the field registry (particle_fields.hpp), which the
// bulk operations below, the halo, migration, checkpoints, snapshots and merge iterate over.
#pragma once

#include "segdem/types.hpp"

#include <vector>

namespace segdem {

// Per-particle constants are stored (not looked up by species) so the hot loops read one array.
struct Particles {
  std::vector<ParticleId> id;
  std::vector<SpeciesIndex> species;
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> inertia; // 2/5 m R^2
  std::vector<Vec3> x;         // position
  std::vector<Vec3> v;         // velocity
  std::vector<Vec3> omega;     // angular velocity
  std::vector<Vec3> f;         // force (owned only; ghosts carry stale values)
  std::vector<Vec3> torque;
  std::vector<Vec3> x_rebuild; // reference position of the lists (rebuild or re-listing)
  std::vector<int> contacts;   // contacts in the last force pass (pairs + walls)
  std::size_t n_owned = 0;

  std::size_t size() const { return id.size(); }
  std::size_t n_ghost() const { return id.size() - n_owned; }

  // Appends one particle at the end (as a ghost if n_owned is not advanced by the caller).
  void push_back(ParticleId pid, SpeciesIndex sp, double r, double m, const Vec3& pos,
                 const Vec3& vel, const Vec3& w);
  // Drops every ghost, keeping the owned particles.
  void drop_ghosts() { resize(n_owned); }
  void resize(std::size_t n);
  // Reorders the first order.size() particles: new slot k takes old slot order[k].
  void permute(const std::vector<std::size_t>& order);
  // The last k particles (just appended) become owned: they move to [n_owned, n_owned + k)
  // and the ghosts move up by k, keeping their order.
  void own_last(std::size_t k);
  // Moves the particle in slot `from` into slot `to` (used by compaction).
  void move_slot(std::size_t from, std::size_t to);
  // Heap bytes held by the arrays (their capacity).
  std::size_t bytes() const;
};

} // namespace segdem
