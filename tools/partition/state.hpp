// The input of segdem-partition: a saved particle state and the cell grid the engine would put
// it on. Serial, no MPI.
#pragma once

#include "segdem/parallel/decomposition.hpp"
#include "segdem/scene.hpp"
#include "segdem/simulation.hpp" // engine_grid: the cells the engine owns

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace segdem::partition_tool {

// Bad input (missing or foreign file, a deck that does not fit the state): what() names it.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct LoadedState {
  std::string state_path;  // the .h5 the particles came from
  std::string deck_source; // the deck file, or "<state> (stored deck)"
  std::int64_t step = 0;
  Scene scene;
  CellGrid grid;
  std::vector<Vec3> x;
  std::vector<double> radius;
};

// `input` is a deck (*.toml) whose [init] from names the state, or a state (.h5: final.h5, a
// snapshot or a checkpoint). For a state, the deck is `deck` if not empty, else the resolved
// deck the file stores; its own [init] is ignored (the state given is the one analysed).
LoadedState load_state(const std::string& input, const std::string& deck);

} // namespace segdem::partition_tool
