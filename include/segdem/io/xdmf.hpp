// XDMF 2 index files so ParaView and VisIt open snapshots and merged runs as a time series of
// point clouds (Polyvertex topology, XYZ geometry). Files are written to a temporary name and
// renamed, so a reader never sees half an index.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace segdem {

// One snapshot file, named relative to the directory of the XDMF file.
struct XdmfFrame {
  std::string h5_file;
  double time = 0;
  std::int64_t n = 0; // particles in the file
};

// A Temporal collection with one Uniform grid per frame, pointing at the snapshot datasets
// /particles/all/{position, radius, species, id, velocity, omega, coordination}. Frames with no
// particles are left out: XDMF readers reject empty arrays.
void write_xdmf_series(const std::string& xdmf_path, const std::vector<XdmfFrame>& frames);

// A merged trajectory written by segdem-merge: per-id tables /particles/all/{id, species,
// radius} [n_max] and time series /particles/all/<field>/value [T][n_max](x3). Each frame t
// selects row t with an XDMF HyperSlab. Particles absent at a frame carry the padding (NaN).
struct XdmfTrajectory {
  std::string h5_file;       // relative to the directory of the XDMF file
  std::vector<double> times; // T frames
  std::int64_t n_max = 0;
};
void write_xdmf_trajectory(const std::string& xdmf_path, const XdmfTrajectory& run);

} // namespace segdem
