// Checks that relate sections, run once the sections they need are read (private to src/io):
// what `run` could not do, or would do to no purpose, `check` refuses.
#pragma once

#include "deck_table.hpp"

namespace segdem::deck {

// Every species' mass, stiffness and Rayleigh time, and every pair's and wall's constants, are
// finite and positive, and every particle is smaller than the domain (a diameter of 1e308 gave
// an infinite mass and NaN contact times). Needs the domain, species and contact law.
void check_materials(const Table& root, const Scene& s);
// The cell grid the engine would build stays within kMaxCells (a +-1e6 m domain asked for
// 1.6e25 cells and died in `run`). Needs the domain, species, neighbor and feed.
void check_cell_count(const Table& root, const Scene& s);
// The feed starts before the run ends (a warning when other particles exist, else an error:
// nothing would run), and inserts at most once per step. Needs the pack and particles read.
void check_feed_timing(const Table& root, Scene& s);
// Snapshot and checkpoint intervals of 0 (none) or at least one step; many snapshots warn.
void check_output_intervals(const Table& root, Scene& s);
// A pack whose particles cannot fit its box: an error above random close packing, a warning
// above what random placement reaches.
void check_pack_capacity(const Table& root, Scene& s);
// A feed whose insertion region, in a steady stream, is fuller than random placement reaches
// (feed_column.hpp): a warning, since the run still works, only slower to fill than asked.
// Needs the species, gravity, time and feed.
void check_feed_capacity(const Table& root, Scene& s);

} // namespace segdem::deck
