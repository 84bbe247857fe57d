// Neighbour search: cell binning plus Verlet lists with a skin, and the bookkeeping that carries
// contact history across rebuilds by partner id. Works on one rank's particles (owned + ghosts);
// no MPI.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"

#include <vector>

namespace segdem {

// Orders the owned particles by (cell, id) so neighbours sit close in memory.
void sort_owned_by_cell(Particles& p, const CellGrid& grid);

// Pairs closer than r_a + r_b + skin with at least one owned member, oriented by id.
void build_pair_list(const Particles& p, const CellGrid& grid, double skin, int n_species,
                     PairList& pairs);
// Owned particles within skin of each wall.
void build_wall_list(const Particles& p, const std::vector<WallSpec>& walls, double skin,
                     WallList& list);
// Each owned particle's pairs in ascending partner id.
void build_gather_list(const Particles& p, const PairList& pairs, GatherList& gather);

// History of every touching contact, one record per owned member, sorted by (owner, partner).
std::vector<HistoryRecord> collect_history(const Particles& p, const PairList& pairs,
                                           const WallList& walls);
// Fills the new lists' history from records (sorted by (owner, partner)); contacts without a
// record start from zero.
void restore_history(const Particles& p, const std::vector<HistoryRecord>& records, PairList& pairs,
                     WallList& walls);
void sort_records(std::vector<HistoryRecord>& records);

} // namespace segdem
