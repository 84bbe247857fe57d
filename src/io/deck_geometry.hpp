// The deck sections that place things in space: [[wall]], [feed], [pack] and [[particle]],
// with the checks that relate them to the domain and to each other (private to src/io).
#pragma once

#include "deck_table.hpp"

namespace segdem::deck {

// Each reads its section of `root` into `s`; they need the domain, species and walls (and the
// feed needs the resolved dt, for its default insertion interval) to be read already.
void read_walls(const Table& root, Scene& s);
void read_feed(const Table& root, Scene& s);
void read_pack(const Table& root, Scene& s);
// [init] from (deck_init.cpp): reads the saved state; needs the domain, species and walls.
void read_init(const Table& root, Scene& s);
void read_particles(const Table& root, Scene& s);

} // namespace segdem::deck
