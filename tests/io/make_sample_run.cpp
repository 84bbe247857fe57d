// io-sample-run DIR: writes a small sample run for the Python checks (check_xdmf.py and
// docs/examples/read_output.py): four snapshots with a growing particle count (one particle
// leaves before the last), spread over the ranks of MPI_COMM_WORLD, and DIR/snapshots.xdmf.
#include "io_test_util.hpp"
#include "segdem/io/xdmf.hpp"

#include <cstdio>
#include <filesystem>
#include <mpi.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  {
    const segdem::Comm comm;
    try {
      if (argc != 2) throw std::runtime_error("usage: io-sample-run DIR");
      const std::string dir = argv[1];
      if (comm.is_root()) {
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
      }
      comm.barrier();
      const int counts[] = {6, 11, 17, 24};
      std::vector<segdem::XdmfFrame> frames;
      for (int frame = 0; frame < 4; ++frame) {
        segdem::Particles p;
        for (int k = 0; k < counts[frame]; ++k) {
          if (frame == 3 && k == 2) continue; // particle 2 left through the outlet
          if ((k + frame) % comm.size() == comm.rank())
            segdem::test::push(p, segdem::test::synthetic(k, frame, true)); // finite: it is merged
        }
        p.n_owned = p.size();
        const segdem::SnapshotMeta meta = segdem::test::sample_meta(100 * frame, 0.5 * frame);
        const std::string name = segdem::snapshot_file_name(frame);
        segdem::write_snapshot(comm, dir + "/" + name, p, meta, {.forces = true});
        frames.push_back({name, meta.time, counts[frame] - (frame == 3 ? 1 : 0)});
      }
      if (comm.is_root()) segdem::write_xdmf_series(dir + "/snapshots.xdmf", frames);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      status = 1;
    }
  }
  MPI_Finalize();
  return status;
}
