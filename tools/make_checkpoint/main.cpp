// segdem-make-checkpoint: writes a valid synthetic checkpoint of N particles for a deck, to
// measure what a resume costs at scale (peak memory per rank, read time) without running a
// simulation that long. A development tool; the state is not physical.
//
//   mpirun -n P segdem-make-checkpoint DECK DIR --particles N [--overlap F] [--overwrite]
//                                      [--set key=value ...]
//
// The deck's domain box is filled with vertical columns of particles, the species alternating
// up a column; neighbours in a column touch with an overlap of F (default 1e-4) of the sum of
// their radii, columns do not touch, so a resume finds about two contacts per particle, each with
// its two history records (a tangential displacement of 1e-7 m). Velocities and spins are zero,
// forces m g. The checkpoint is at step 1 (t = dt), so `segdem run DECK --resume DIR` continues
// from it, and `--set time.duration=<dt>` makes a resume that reads and checks everything and
// stops before the first step ("already complete"). Each rank generates and writes its own block
// of ids: no rank holds more than N/P particles. The deck must place no particles itself
// (no [pack], [[particle]] or [init]) and feeds none (its [feed], if any, is left unstarted).
// Writes DIR/checkpoint_a.h5 (with the default cell->rank map of P ranks) and
// DIR/deck.resolved.toml.
#include "segdem/io/checkpoint.hpp"
#include "segdem/io/deck.hpp"
#include "segdem/io/deck_diff.hpp"
#include "segdem/simulation.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mpi.h>

using namespace segdem;
namespace fs = std::filesystem;

namespace {

struct Lattice {
  Vec3 lo = Vec3::Zero();
  double pitch = 0;      // between column axes, x and y
  int nx = 0, ny = 0;    // columns
  std::vector<double> z; // centre heights up one column
  std::int64_t capacity() const { return std::int64_t(nx) * ny * std::int64_t(z.size()); }
};

// Columns of touching particles filling [lo, hi): species k % n_species at place k of a column.
Lattice lattice(const Scene& scene, const MaterialTable& m, double overlap) {
  const int n_species = m.n_species();
  double r_max = 0;
  for (int s = 0; s < n_species; ++s) r_max = std::max(r_max, m.species(s).radius);
  const Vec3 lo = scene.domain_lo, hi = scene.domain_hi;
  const double margin = 1.05 * r_max;
  Lattice l;
  l.pitch = 2.1 * r_max;
  l.lo = lo + Vec3(margin, margin, 0.0);
  l.nx = std::max(0, int(std::floor((hi.x() - lo.x() - 2 * margin) / l.pitch)) + 1);
  l.ny = std::max(0, int(std::floor((hi.y() - lo.y() - 2 * margin) / l.pitch)) + 1);
  double z = lo.z() + margin;
  for (int k = 0;; ++k) {
    const double r = m.species(k % n_species).radius;
    if (k > 0) z += (m.species((k - 1) % n_species).radius + r) * (1.0 - overlap);
    if (z + margin >= hi.z()) break;
    l.z.push_back(z);
  }
  return l;
}

int make(const Comm& comm, const std::string& deck, const std::string& dir, std::int64_t n,
         double overlap, bool overwrite, const std::vector<std::string>& overrides) {
  const Scene scene = read_deck(deck, overrides);
  if (scene.pack.enabled || !scene.particles.empty() || !scene.init.particles.empty())
    throw std::runtime_error(deck +
                             ": the deck places particles itself ([pack], [[particle]] or "
                             "[init]); segdem-make-checkpoint needs a deck that places none");
  if (n < 1) throw std::runtime_error("--particles must be at least 1");
  if (!(overlap >= 0 && overlap < 0.5))
    throw std::runtime_error("--overlap: expected 0 <= F < 0.5");
  Simulation sim(scene, comm); // the grid and the default cell -> rank map of a resume on P ranks
  const MaterialTable& mat = sim.materials();
  const Lattice l = lattice(scene, mat, overlap);
  if (n > l.capacity())
    throw std::runtime_error(deck + ": the domain box holds at most " +
                             std::to_string(l.capacity()) + " particles of this lattice (" +
                             std::to_string(l.nx) + " x " + std::to_string(l.ny) + " columns of " +
                             std::to_string(l.z.size()) + ")");
  // Fill whole columns, x fastest, so that every slab of the default map gets its share.
  const std::int64_t per_column = std::int64_t(l.z.size());
  const int n_species = mat.n_species();
  const std::int64_t first = n * comm.rank() / comm.size();
  const std::int64_t last = n * (comm.rank() + 1) / comm.size();
  Particles p;
  std::vector<HistoryRecord> records;
  p.resize(std::size_t(last - first));
  records.reserve(std::size_t(2 * (last - first)));
  for (std::int64_t id = first; id < last; ++id) {
    const std::size_t i = std::size_t(id - first);
    const std::int64_t column = id / per_column, k = id % per_column;
    const int s = int(k % n_species);
    const SpeciesConstants& sp = mat.species(s);
    p.id[i] = id;
    p.species[i] = s;
    p.radius[i] = sp.radius;
    p.mass[i] = sp.mass;
    p.inertia[i] = sp.inertia;
    p.x[i] = Vec3(l.lo.x() + double(column % l.nx) * l.pitch,
                  l.lo.y() + double(column / l.nx) * l.pitch, l.z[std::size_t(k)]);
    p.f[i] = sp.mass * scene.gravity;
    int touching = 0;
    for (const std::int64_t partner : {id - 1, id + 1}) {
      const std::int64_t pk = partner - column * per_column; // place in this column
      if (pk < 0 || pk >= per_column || partner >= n) continue;
      HistoryRecord r{};
      r.owner = id;
      r.partner = partner;
      r.element = 0;
      r.value[0] = 1e-7;
      records.push_back(r);
      ++touching;
    }
    p.contacts[i] = touching;
  }
  p.x_rebuild = p.x;
  p.n_owned = p.size();

  std::string problem;
  if (comm.is_root()) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !overwrite)
      problem = dir + " already exists (--overwrite replaces its checkpoint)";
    else if (!fs::create_directories(dir, ec) && ec)
      problem = "cannot create " + dir + ": " + ec.message();
    else
      std::ofstream(fs::path(dir) / "deck.resolved.toml") << scene.resolved_toml;
  }
  if (const Comm::Failure f = comm.first_failure(problem.empty() ? 0 : 1, problem); f.code)
    throw std::runtime_error(f.message);

  CheckpointHeader h;
  h.step = 1;
  h.dt = scene.time.dt;
  h.time = scene.time.dt;
  h.next_id = n;
  h.expected = n;
  h.snapshot_count = 0;
  h.n_ranks = comm.size();
  h.deck_text = scene.resolved_toml;
  h.deck_sha256 = physics_fingerprint(scene.resolved_toml);
  h.feed.fed_volume.assign(std::size_t(n_species), 0.0);
  const std::string path = checkpoint_path(dir, 0);
  write_checkpoint(comm, path, p, records, h, cell_map(sim.decomposition()));
  const std::int64_t n_records = comm.sum(std::int64_t(records.size()));
  if (comm.is_root())
    std::printf("wrote %s: %lld particles (%d x %d columns of up to %lld), %lld history records, "
                "step 1, %d ranks' map\n",
                path.c_str(), static_cast<long long>(n), l.nx, l.ny,
                static_cast<long long>(per_column), static_cast<long long>(n_records), comm.size());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  CLI::App app{"segdem-make-checkpoint: a synthetic checkpoint of N particles for a deck"};
  std::string deck, dir;
  std::int64_t n = 0;
  double overlap = 1e-4;
  bool overwrite = false;
  std::vector<std::string> overrides;
  app.add_option("deck", deck, "deck file (TOML): a domain box, no particles placed")->required();
  app.add_option("dir", dir, "output directory: DIR/checkpoint_a.h5")->required();
  app.add_option("--particles", n, "number of particles")->required();
  app.add_option("--overlap", overlap, "overlap of touching neighbours, fraction of r_i + r_j");
  app.add_flag("--overwrite", overwrite, "write into an existing directory");
  app.add_option("--set", overrides, "override a deck key: section.key=value (repeatable)");
  int code = 0;
  {
    const Comm comm;
    try {
      app.parse(argc, argv);
      code = make(comm, deck, dir, n, overlap, overwrite, overrides);
    } catch (const CLI::ParseError& e) {
      code = comm.is_root() ? app.exit(e) : 2;
    } catch (const std::exception& e) {
      if (comm.is_root()) std::fprintf(stderr, "error: %s\n", e.what());
      code = 2;
    }
  }
  MPI_Finalize();
  return code;
}
