// bench-io DIR [SNAPSHOTS [PARTICLES]]: writes SNAPSHOTS synthetic snapshots of PARTICLES
// particles (default 100 x 80,000) collectively into DIR, with ids interleaved across ranks, and
// prints the write time per snapshot and the bytes per particle. Run under mpiexec for N ranks.
// Figures only; no pass/fail. tools/merge/bench_merge.sh times segdem-merge on the result.
#include "segdem/io/sha256.hpp"
#include "segdem/io/snapshot.hpp"
#include "segdem/io/xdmf.hpp"
#include "segdem/parallel/comm.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mpi.h>
#include <string>
#include <vector>

namespace {

segdem::Particles make_particles(const segdem::Comm& comm, std::int64_t n_total, int frame) {
  segdem::Particles p;
  for (std::int64_t id = comm.rank(); id < n_total; id += comm.size()) {
    const double s = double(id) * 1e-3 + frame * 1e-4;
    p.push_back(id, std::int32_t(id % 2), id % 2 ? 2.5e-3 : 1e-3, 1e-4,
                segdem::Vec3(s, 0.5 * s, 0.25 * s), segdem::Vec3(0.1, -0.2, frame * 0.01),
                segdem::Vec3(1.0, 2.0, 3.0));
    p.contacts.back() = int(id % 7);
  }
  p.n_owned = p.size();
  return p;
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  {
    segdem::Comm comm;
    if (argc < 2) {
      if (comm.is_root()) std::fprintf(stderr, "usage: bench-io DIR [SNAPSHOTS [PARTICLES]]\n");
      MPI_Finalize();
      return 2;
    }
    const std::string dir = argv[1];
    const int snapshots = argc > 2 ? std::stoi(argv[2]) : 100;
    const std::int64_t n = argc > 3 ? std::stoll(argv[3]) : 80000;
    if (comm.is_root()) std::filesystem::create_directories(dir);
    comm.barrier();

    segdem::SnapshotMeta meta;
    meta.deck_text = "[scene]\nname = \"bench-io\"\n";
    meta.deck_sha256 = segdem::sha256_hex(meta.deck_text);
    meta.species_names = {"small", "large"};
    meta.box_hi = segdem::Vec3(1, 1, 1);
    std::vector<double> times;
    std::vector<segdem::XdmfFrame> frames;
    std::uintmax_t bytes = 0;
    for (int k = 0; k < snapshots; ++k) {
      const segdem::Particles p = make_particles(comm, n, k);
      meta.step = 1000 * k;
      meta.time = 0.01 * k;
      meta.observables = {{"kinetic_energy", 1.0 + k}, {"n_contacts", 3.0 * k}};
      const std::string name = segdem::snapshot_file_name(k);
      comm.barrier();
      const double t0 = MPI_Wtime();
      segdem::write_snapshot(comm, dir + "/" + name, p, meta);
      times.push_back(comm.max(MPI_Wtime() - t0));
      frames.push_back({name, meta.time, n});
      if (comm.is_root()) bytes += std::filesystem::file_size(dir + "/" + name);
    }
    if (comm.is_root()) {
      segdem::write_xdmf_series(dir + "/snapshots.xdmf", frames);
      std::vector<double> sorted = times;
      std::sort(sorted.begin(), sorted.end());
      double sum = 0;
      for (double t : times) sum += t;
      const double mean = sum / snapshots;
      const double per_snap = double(bytes) / snapshots;
      std::printf("bench-io: %d ranks, %d snapshots x %lld particles\n", comm.size(), snapshots,
                  static_cast<long long>(n));
      std::printf("  write time per snapshot: mean %.4f s, median %.4f s, min %.4f s, max %.4f s\n",
                  mean, sorted[sorted.size() / 2], sorted.front(), sorted.back());
      std::printf("  file size per snapshot: %.0f bytes = %.1f bytes per particle\n", per_snap,
                  per_snap / double(n));
      std::printf("  write rate: %.1f MB/s, %.2f us per particle\n", per_snap / mean / 1e6,
                  mean / double(n) * 1e6);
    }
  }
  MPI_Finalize();
  return status;
}
