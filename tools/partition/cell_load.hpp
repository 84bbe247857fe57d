// Per-cell particle and contact counts of a state, and the per-cell work model
// work = a + b * particles + c * contacts (ns per step). Serial, no MPI.
#pragma once

#include "segdem/parallel/decomposition.hpp"

#include <cstdint>
#include <vector>

namespace segdem::partition_tool {

// Touching pairs between two different cells, kept so that a map's cross-rank contacts (which
// both ranks evaluate) can be counted without revisiting particles.
struct CellPairContacts {
  CellIndex a = 0, b = 0; // a < b
  std::int64_t contacts = 0;
};

struct CellCounts {
  std::vector<double> particles;       // per cell
  std::vector<double> contacts;        // per cell: each touching pair counts 1/2 in each end's cell
  std::vector<CellPairContacts> cross; // touching pairs whose ends lie in different cells
  std::int64_t total_contacts = 0;
};

// Counts particles per cell and touching pairs (|x_i - x_j| < r_i + r_j) with a cell list on
// `grid`; its cells are at least a largest diameter wide, so touching pairs lie in the same or
// in 26-neighbouring cells. O(particles * neighbours per cell).
CellCounts count_cells(const CellGrid& grid, const std::vector<Vec3>& x,
                       const std::vector<double>& radius);

struct WorkModel {
  double cell_ns = 0;     // a: per cell, occupied or not
  double particle_ns = 0; // b: per owned particle
  double contact_ns = 0;  // c: per touching pair
};

std::vector<double> cell_work(const CellCounts& counts, const WorkModel& model);

} // namespace segdem::partition_tool
