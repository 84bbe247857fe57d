// summary.json of segdem-analyze: what was analysed, with which settings, and the final state's
// figures, including the single-number segregation measure that sweeps collect.
#pragma once

#include "analysis.hpp"
#include "frame.hpp"

#include <string>
#include <vector>

namespace segdem::analyze {

struct SummaryInput {
  const FrameSource* source = nullptr;
  const AnalysisContext* ctx = nullptr;
  const Frame* final_frame = nullptr;
  BedFigures final_bed;
  std::size_t tracked = 0;
  std::vector<std::string> warnings;
};

std::string summary_json(const SummaryInput& in);

} // namespace segdem::analyze
