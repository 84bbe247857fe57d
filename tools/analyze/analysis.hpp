// The analysis of one frame: every per-snapshot table of segdem-analyze as CSV rows, plus the
// bed-wide figures that summary.json reports for the final state. Serial and MPI-free: the
// driver (main.cpp) hands frames to ranks and gathers the rows.
#pragma once

#include "contacts.hpp"
#include "frame.hpp"
#include "hopper_geometry.hpp"
#include "mixing.hpp"
#include "segdem/scene.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace segdem::analyze {

struct AnalysisOptions {
  double gap = 0;        // contact if centre distance < (1 + gap)(r_i + r_j)
  double v_still = 0.05; // m/s: faster particles are "moving" and left out of bed indices
  int layers = 5;        // height layers between the lowest and highest resting particle
  int annuli = 5;        // bins of r / R(h) in [0, 1]
  double lacey_cell = 0; // m; 0: 2.5 large diameters (or 2.5 diameters of one species)
  int lacey_min = 10;    // cells with fewer resting particles are dropped
  double field_bin = 0;  // m, bins of the (r, h) velocity field; 0: 2 large diameters
};

struct TableInfo {
  const char* name;   // file name without .csv
  const char* header; // CSV header line
  const char* what;   // one line for --help and summary.json
};
// Every per-frame table, in output order.
const std::vector<TableInfo>& frame_tables();
// Tables of the final state and of the tracked particles (written by the driver).
const std::vector<TableInfo>& run_tables();

// Everything an analysis needs besides the frame.
struct AnalysisContext {
  Scene scene;
  HopperGeometry geometry;
  std::optional<BinaryMixture> mixture; // nullopt: no mixing tables (mixture_why says why)
  std::string mixture_why;
  MixingReference reference;
  AnalysisOptions options; // lacey_cell and field_bin resolved (> 0)
};
AnalysisContext make_context(const Scene& scene, const AnalysisOptions& options);

// The bed-wide numbers of one frame (a row of mixing_bed.csv; summary.json for the final state).
struct BedFigures {
  std::int64_t n = 0, n_sampled = 0, n_moving = 0, n_no_contact = 0, cn_mismatch = 0;
  std::int64_t n_beyond_wall = 0; // r / R(h) > 1 (binned in the outer annulus)
  MixingValues mixing;
  LaceyResult lacey;
  double segregation = 0, c_centre_over_chi = 0, c_wall_over_chi = 0;
  std::vector<double> mean_cn_particle, mean_cn_wall; // per species (NaN if none)
};

struct FrameResult {
  std::map<std::string, std::string> rows; // table name -> CSV rows (no header)
  BedFigures bed;
};

FrameResult analyse_frame(const Frame& f, const AnalysisContext& ctx);

// Per particle of the final state: position, height, r, r/R, speed, contacts, sample values.
std::string final_particle_rows(const Frame& f, const AnalysisContext& ctx);

// The measured well-mixed reference: S^2 and mean unlike fraction over the sampled particles of
// a state of the same mixture (species matched by name and diameter).
MixingReference measure_reference(const Frame& ref, const Scene& ref_scene,
                                  const AnalysisContext& ctx);

} // namespace segdem::analyze
