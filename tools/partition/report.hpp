// segdem-partition's output: a fixed-width table on stdout and the same figures as JSON.
#pragma once

#include "evaluate.hpp"
#include "segdem/parallel/partition.hpp"
#include "state.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace segdem::partition_tool {

struct Report {
  const LoadedState* state = nullptr;
  const CellCounts* counts = nullptr;
  CostModel cost;
  double ubvec = 0;
  MetisOptions metis;
  std::vector<MapFigures> rows;
};

void print_table(std::ostream& out, const Report& r);
void write_json(std::ostream& out, const Report& r);

} // namespace segdem::partition_tool
