// Neighbour search: cell binning plus Verlet lists with a skin, and the per-pass gather order.
// Works on one rank's particles (owned + ghosts); no MPI.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"

#include <vector>

namespace segdem {

// Orders the owned particles (and their records) by (cell, id) so neighbours sit close in
// memory, but only when more than max_disorder of them are out of that order: a settled bed
// keeps its order, and nothing computed depends on it. Returns whether it sorted.
bool sort_owned_by_cell(Particles& p, const CellGrid& grid, ParticleRecords& records,
                        double max_disorder);

// Pairs closer than r_a + r_b + skin with at least one owned member, oriented by id.
void build_pair_list(const Particles& p, const CellGrid& grid, double skin, int n_species,
                     PairList& pairs);
// Owned particles within skin of each wall.
void build_wall_list(const Particles& p, const std::vector<WallSpec>& walls, double skin,
                     WallList& list);
// Appends owned particle i's wall candidates (the caller keeps the CSR offsets).
void append_wall_candidates(const Particles& p, std::size_t i, const std::vector<WallSpec>& walls,
                            double skin, WallList& list);
// Appends the candidate pairs of the particles in slots `fresh` (just inserted, owned or
// ghost) with every particle here, closer than r_a + r_b + skin, at least one member owned,
// each pair once. Returns how many it added.
std::size_t add_pairs_of_new(const Particles& p, const std::vector<std::int32_t>& fresh,
                             double skin, int n_species, PairList& pairs);
// Each owned particle's touching pairs in ascending partner id.
void build_gather_list(const Particles& p, const PairList& pairs, const TouchingPairs& touch,
                       GatherList& gather);

} // namespace segdem
