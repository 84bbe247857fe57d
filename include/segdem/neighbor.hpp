// Neighbour search: cell binning plus Verlet lists with a skin, and the per-pass gather order.
// Works on one rank's particles (owned + ghosts); no MPI.
#pragma once

#include "segdem/contact_lists.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/particles.hpp"
#include "segdem/scene.hpp"

#include <vector>

namespace segdem {

// Orders the owned particles (and their records) by (cell, id), the cells in Z (Morton) order,
// so neighbours sit close in memory in all three directions (in row-major order the next layer
// of cells is a whole layer of particles away, beyond the L2 cache of a large bed), but only when
// more than max_disorder of them are out of that order: a settled bed keeps its order, and nothing
// computed depends on it. Returns whether it sorted.
bool sort_owned_by_cell(Particles& p, const CellGrid& grid, ParticleRecords& records,
                        double max_disorder);

// How far a particle may move before the lists expire (its allowance): half the skin, more
// for a fast particle (so a falling stream does not force a rebuild every few steps), but
// never so much that a listed pair could reach past the ghost layer: a_i + a_j <= E - r_i - r_j
// for any two particles when a_i <= (E - r_i - r_max) / 2, with E the ownership cell edge.
// A pure function of speed and radius, so owner and ghost copies agree to the bit.
struct AllowanceRule {
  double half_skin = 0;
  double dt = 0;
  double steps_ahead = 100; // a fast particle's allowance lasts about this many steps
  double cell_edge = 0;     // smallest ownership cell edge
  double r_max = 0;         // largest particle radius of the scene
  double operator()(double speed, double radius) const;
  double max_cap(double r_min) const; // the largest allowance any particle can get
};

// Pairs closer than r_a + r_b + a_a + a_b (allowances by slot, owned and ghosts; `base` the
// smallest, half the skin) with at least one owned member, oriented by id, each once.
void build_pair_list(const Particles& p, const std::vector<double>& allow, double base,
                     int n_species, PairList& pairs);
// Appends the candidates of the movers (slots in `movers`, flagged in is_mover by slot): every
// particle j closer to a mover m than r_m + r_j + a_m + a_j, both at their reference positions
// p.x_rebuild (the movers' just reset), at least one of the two owned, a pair of two movers
// once. The caller has dropped the movers' old candidates. Returns how many it added.
std::size_t add_pairs_of_movers(const Particles& p, const std::vector<double>& allow,
                                const std::vector<std::int32_t>& movers,
                                const std::vector<std::uint8_t>& is_mover, int n_species,
                                PairList& pairs);
// Owned particles within twice their allowance of each wall.
void build_wall_list(const Particles& p, const std::vector<WallSpec>& walls,
                     const std::vector<double>& allow, WallList& list);
// Appends owned particle i's wall candidates within `reach` (the caller keeps the offsets).
void append_wall_candidates(const Particles& p, std::size_t i, const std::vector<WallSpec>& walls,
                            double reach, WallList& list);
// Appends the candidate pairs of the particles in slots `fresh` (just inserted, owned or
// ghost) with every particle here, closer than r_a + r_b + skin, at least one member owned,
// each pair once (r_max: the largest radius of the scene). Returns how many it added.
std::size_t add_pairs_of_new(const Particles& p, const std::vector<std::int32_t>& fresh,
                             double skin, double r_max, int n_species, PairList& pairs);
// Each owned particle's candidate pairs in ascending partner id.
void build_gather_list(const Particles& p, const PairList& pairs, GatherList& gather);
// After an insertion: the owned particles from gather.offset.size() - 1 on are new, and so are
// the candidates from `first_new` on; merges them in, keeping every particle's order.
void extend_gather_list(const Particles& p, const PairList& pairs, std::size_t first_new,
                        GatherList& gather);

} // namespace segdem
