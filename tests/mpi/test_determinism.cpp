// Rank-count independence (design.md 2.3): a scene run on however many ranks this executable was
// launched with must end, after sorting by particle id, in exactly the bits of the same scene run
// on one rank. Each test is self-contained at every rank count: rank 0 also runs the scene alone
// on a one-rank sub-communicator (the reference), the two runs advance in lockstep, and every
// `check_every` steps the owned particles of all ranks are gathered and compared with memcmp.
// Stopping at the first differing checkpoint tells the engine developer when the runs parted, and
// the first differing particle and field tell them where.
//
// Besides bitwise equality each checkpoint also checks that the global particle count equals the
// number inserted and that no id is owned twice.
//
// Run with any number of ranks, e.g. `mpiexec -n 3 test_mpi_determinism
// --gtest_filter=Determinism.SettledBed`.
#include "segdem/app/balance_log.hpp"
#include "segdem/parallel/migrate.hpp"
#include "segdem/simulation.hpp"
#include "state_compare.hpp"
#include "test_scenes.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <mpi.h>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

using namespace segdem;
using segdem::test::StateRecord;

namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int world_size() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

// A communicator holding world rank 0 alone (MPI_COMM_NULL elsewhere). Collective to create.
class RankZeroComm {
public:
  RankZeroComm() {
    MPI_Comm_split(MPI_COMM_WORLD, world_rank() == 0 ? 0 : MPI_UNDEFINED, 0, &comm_);
  }
  ~RankZeroComm() {
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  }
  RankZeroComm(const RankZeroComm&) = delete;
  RankZeroComm& operator=(const RankZeroComm&) = delete;
  bool here() const { return comm_ != MPI_COMM_NULL; }
  MPI_Comm get() const { return comm_; }

private:
  MPI_Comm comm_ = MPI_COMM_NULL;
};

// A barrier that sleeps while it waits, so ranks idling while rank 0 computes the reference do
// not take the (oversubscribed) cores from it.
void idle_barrier(MPI_Comm comm) {
  MPI_Request req;
  MPI_Ibarrier(comm, &req);
  int done = 0;
  for (;;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

std::string broadcast_string(const Comm& comm, const std::string& s, int root) {
  std::vector<char> buf(s.begin(), s.end());
  comm.broadcast_bytes(buf, root);
  return std::string(buf.begin(), buf.end());
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What a lockstep run saw, identical on every rank.
struct LockstepResult {
  std::string failure; // empty when every checkpoint matched
  std::int64_t steps = 0;
  std::int64_t particles = 0;
  std::int64_t max_ghosts = 0;   // most ghosts held at a checkpoint, summed over ranks
  std::int64_t rank_changes = 0; // particles seen on another rank than at the last checkpoint
  std::int64_t rebuilds = 0;
  std::int64_t max_pair_contacts = 0; // most touching pairs at a checkpoint
  std::int64_t rebalances = 0;        // repartitions applied by the run under test
};

// Every digit of a double.
std::string exact(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Called on every rank between chunks of the run under test (not on the reference).
using BetweenChunks = std::function<void(Simulation& par, std::int64_t steps_done)>;

// Runs `scene` for `steps` steps on MPI_COMM_WORLD and, on rank 0, alone; compares every
// `check_every` steps. Collective over MPI_COMM_WORLD.
LockstepResult run_lockstep(const Scene& scene, std::int64_t steps, std::int64_t check_every,
                            const BetweenChunks& between = {}) {
  const Comm world(MPI_COMM_WORLD);
  RankZeroComm solo; // declared before the simulations: freed after them
  LockstepResult res;
  double t_par = 0, t_ref = 0;
  std::optional<Simulation> ref;
  Simulation par(scene, world);
  // A copy the lists do not read is NaN between full refreshes: a step that read one anyway
  // (the refresh ships only the listed copies) would show in the bits.
  par.set_poison_unlisted_ghosts(true);
  if (solo.here()) ref.emplace(scene, Comm(solo.get()));
  std::map<std::int64_t, std::int64_t> last_rank;

  while (res.steps < steps && res.failure.empty()) {
    const std::int64_t n = std::min(check_every, steps - res.steps);
    // The run under test. An engine error here is collective (every rank throws at once).
    auto t0 = std::chrono::steady_clock::now();
    std::string par_error;
    try {
      par.run_steps(n);
    } catch (const std::exception& e) {
      par_error =
          std::string("run on ") + std::to_string(world.size()) + " ranks threw: " + e.what();
    }
    t_par += seconds_since(t0);
    // The reference on rank 0 alone; the other ranks wait, sleeping.
    t0 = std::chrono::steady_clock::now();
    std::string ref_error;
    if (ref) {
      try {
        ref->run_steps(n);
      } catch (const std::exception& e) {
        ref_error = std::string("1-rank reference threw: ") + e.what();
      }
    }
    t_ref += seconds_since(t0);
    idle_barrier(MPI_COMM_WORLD);
    res.steps += n;
    if (!par_error.empty()) {
      res.failure = par_error;
      break;
    }

    const std::vector<StateRecord> got = segdem::test::gather_sorted(world, par.particles());
    const std::int64_t ghosts = world.sum(static_cast<std::int64_t>(par.particles().n_ghost()));
    res.max_ghosts = std::max(res.max_ghosts, ghosts);
    const GlobalStats par_stats = par.stats();
    res.max_pair_contacts = std::max(res.max_pair_contacts, par_stats.pair_contacts);
    for (const StateRecord& r : got) {
      auto it = last_rank.find(r.id);
      if (it != last_rank.end() && it->second != r.rank) ++res.rank_changes;
      last_rank[r.id] = r.rank;
    }
    std::string problem;
    if (static_cast<std::int64_t>(got.size()) != par.particles_expected()) {
      problem = "global particle count " + std::to_string(got.size()) + " differs from the " +
                std::to_string(par.particles_expected()) + " inserted";
    }
    if (problem.empty()) problem = segdem::test::duplicate_ids(got);
    if (problem.empty() && ref) {
      if (!ref_error.empty()) {
        problem = ref_error;
      } else {
        const Comm solo_comm(solo.get());
        problem = segdem::test::first_difference(
            segdem::test::gather_sorted(solo_comm, ref->particles()), got);
        // The snapshots' observables too: the kinetic energy per species, bit for bit.
        const std::vector<double> ke = ref->stats().kinetic_energy;
        for (std::size_t k = 0; k < ke.size() && problem.empty(); ++k)
          if (std::memcmp(&ke[k], &par_stats.kinetic_energy[k], sizeof(double)) != 0)
            problem = "kinetic energy of species " + std::to_string(k) + ": " +
                      exact(par_stats.kinetic_energy[k]) + " J, 1 rank " + exact(ke[k]) +
                      " J (a sum that depends on the rank count)";
      }
    }
    problem = broadcast_string(world, problem, 0);
    if (!problem.empty()) {
      res.failure = "scene '" + scene.name + "' on " + std::to_string(world.size()) +
                    " ranks, checkpoint after step " + std::to_string(res.steps) + ": " + problem;
    }
    res.particles = static_cast<std::int64_t>(got.size());
    if (between && res.failure.empty() && res.steps < steps) between(par, res.steps);
  }
  const GlobalStats st = par.stats();
  res.rebuilds = par.rebuilds();
  for (const RebalanceEvent& e : par.rebalance_events()) res.rebalances += e.applied ? 1 : 0;
  if (world.is_root()) {
    for (const RebalanceEvent& e : par.rebalance_events())
      std::printf("[%s] %s\n", scene.name.c_str(), describe(e).c_str());
    std::printf(
        "[%s] %d ranks: %lld steps, %lld particles, %lld pair + %lld wall contacts at "
        "the end, %lld rebuilds, up to %lld ghosts and %lld pair contacts, %lld rank changes; run "
        "%.2f s, 1-rank reference %.2f s\n",
        scene.name.c_str(), world.size(), static_cast<long long>(res.steps),
        static_cast<long long>(res.particles), static_cast<long long>(st.pair_contacts),
        static_cast<long long>(st.wall_contacts), static_cast<long long>(res.rebuilds),
        static_cast<long long>(res.max_ghosts), static_cast<long long>(res.max_pair_contacts),
        static_cast<long long>(res.rank_changes), t_par, t_ref);
    std::fflush(stdout);
  }
  return res;
}

WallSpec hopper_cone() {
  ConeWall c;
  c.bottom_center = Vec3(0, 0, 0);
  c.axis = Vec3::UnitZ();
  c.bottom_radius = 0.006;
  c.top_radius = 0.045;
  c.height = 0.06;
  return WallSpec{"cone", c};
}

WallSpec outlet_plate() {
  PlaneWall p;
  p.point = Vec3(0, 0, 0);
  p.normal = Vec3::UnitZ();
  p.outer_radius = 0.012;
  return WallSpec{"outlet-plate", p};
}

// The paper's mixture and full default law (Hertz damped, Mindlin, constant-torque rolling) in
// the demo hopper: a cone frustum closed by a bottom plate, under gravity.
Scene hopper_scene(const char* name, double dt) {
  Scene s = scenes::paper_scene(dt, 1.0);
  s.name = name;
  s.seed = 2026;
  s.domain_lo = Vec3(-0.05, -0.05, -0.005);
  s.domain_hi = Vec3(0.05, 0.05, 0.09);
  s.gravity = Vec3(0, 0, -9.81);
  s.walls = {hopper_cone(), outlet_plate()};
  return s;
}

// The grid and N-rank decomposition a scene gets (a Simulation with the scene's particles
// removed; construction is cheap and involves no communication).
Decomposition decomposition_of(Scene s) {
  s.particles.clear();
  s.pack.enabled = false;
  s.feed.enabled = false;
  Simulation probe(s, Comm(MPI_COMM_WORLD));
  return probe.decomposition();
}

// The first cell layer along the slab axis owned by another rank than layer 0, or the middle
// layer on one rank.
int first_cut_layer(const Decomposition& dec, int& axis) {
  const auto dims = dec.grid().dims();
  axis = dims[1] > dims[0] ? 1 : 0;
  std::array<int, 3> c{0, 0, 0};
  const int r0 = dec.owner(dec.grid().index(c));
  for (int k = 1; k < dims[axis]; ++k) {
    c[axis] = k;
    if (dec.owner(dec.grid().index(c)) != r0) return k;
  }
  return dims[axis] / 2;
}

Vec3 grid_point(const CellGrid& g, double i, double j, double k) {
  return g.lo() + Vec3(i * g.cell_edge().x(), j * g.cell_edge().y(), k * g.cell_edge().z());
}

} // namespace

// 1. A dense bed settling in the cone: ~1500 particles packed loosely above the bottom plate fall,
// collide and come to rest against the cone and the plate. Long-lived contacts carry Mindlin and
// rolling history across rank cuts and through migrations. Fails if any part of the force pass
// depends on which rank computes it: pair orientation, summation order, a ghost field missing
// from the refresh, history lost or misfiled on migration, wall lists built differently, or
// the neighbour rebuild decided locally.
TEST(Determinism, SettledBed) {
  Scene s = hopper_scene("settled-bed", 2e-5);
  s.pack.enabled = true;
  s.pack.count = 1500;
  s.pack.lo = Vec3(-0.045, -0.045, 0.0);
  s.pack.hi = Vec3(0.045, 0.045, 0.06);
  s.pack.max_attempts = 1000;
  const LockstepResult r = run_lockstep(s, 10000, 1000);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 1500) << "the pack should place every particle";
  if (world_size() > 1) EXPECT_GT(r.max_ghosts, 0) << "the bed must straddle a rank cut";
}

// 2. Filling through the cone: a circular inlet on the cone axis (so on the x = 0 cut of 2 and 4
// ranks, and wide enough to cross the +-x/6 cuts of 3 ranks) drops a stream that lands and
// heaps at the bottom. Insertion runs on every rank from the counter-based stream; fails if an
// event places different particles or ids on different rank counts (obstacles gathered
// incompletely, rank-dependent order), if new particles are kept by the wrong rank, or for any
// of the reasons of test 1 as the stream and heap cross rank boundaries.
TEST(Determinism, FeedThroughCone) {
  Scene s = hopper_scene("feed-through-cone", 1e-5);
  s.feed.enabled = true;
  s.feed.shape = InletShape::Circle;
  s.feed.center = Vec3(0, 0, 0.062);
  s.feed.diameter = 0.05;
  s.feed.region_height = 0.02;
  s.feed.mass_rate = 0.1;
  s.feed.velocity = Vec3(0, 0, -1.5);
  s.feed.interval = 0.002;
  s.feed.target_count = 400;
  s.feed.max_attempts = 50;
  const LockstepResult r = run_lockstep(s, 12000, 1000);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 400) << "the feed should reach its target count";
  if (world_size() > 1) {
    EXPECT_GT(r.max_ghosts, 0) << "the stream must straddle a rank cut";
    EXPECT_GT(r.rank_changes, 0) << "particles must migrate between ranks";
  }
}

// 2b. Feeding onto an existing bed: a packed bed settles, then the feed starts and its stream
// lands on the bed while contacts cross the rank cut. Every insertion changes particle storage
// on the ranks that receive new particles; fails if contact history is filed under the wrong
// partner there (the cross-rank springs would then differ between the two ranks that compute
// them), or if an event sees the bed differently on different rank counts.
TEST(Determinism, FeedOntoBed) {
  Scene s = hopper_scene("feed-onto-bed", 2e-5);
  s.pack.enabled = true;
  s.pack.count = 800;
  s.pack.lo = Vec3(-0.045, -0.045, 0.0);
  s.pack.hi = Vec3(0.045, 0.045, 0.05);
  s.pack.max_attempts = 1000;
  s.feed.enabled = true;
  s.feed.shape = InletShape::Circle;
  s.feed.center = Vec3(0, 0, 0.062);
  s.feed.diameter = 0.04;
  s.feed.region_height = 0.02;
  s.feed.mass_rate = 0.05;
  s.feed.velocity = Vec3(0, 0, -1.0);
  s.feed.start_time = 0.08;
  s.feed.interval = 0.002;
  s.feed.target_count = 200;
  s.feed.max_attempts = 50;
  const LockstepResult r = run_lockstep(s, 9000, 500);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_GT(r.particles, 800) << "the feed should have added particles to the bed";
  if (world_size() > 1) EXPECT_GT(r.max_ghosts, 0) << "the bed must straddle a rank cut";
}

// 3. Particles centred exactly on cell faces and on cell corners where 4 (an edge) or 8 cells
// meet, on and around the first rank cut, dropping onto a floor so they pile up across it. Half
// of them start with no horizontal velocity, so they stay exactly on their vertical cell edges
// through many rebuilds until something hits them. Points on a boundary are where a
// rank-dependent rounding of the cell of a position would show: a particle binned into a
// different cell by the halo than by the migration, or kept by two ranks or none. Fails on such
// a lost or duplicated particle, on a missing ghost (a contact computed on one side only), or on
// any difference in the resulting contact forces.
TEST(Determinism, CellBoundariesAndCorners) {
  Scene s = scenes::paper_scene(5e-6, 1.0);
  s.name = "cell-boundaries";
  s.gravity = Vec3(0, 0, -9.81);
  const Decomposition dec = decomposition_of(s);
  const CellGrid& g = dec.grid();
  int axis = 0;
  const int cut = first_cut_layer(dec, axis);
  const int side = axis == 0 ? 1 : 0; // the other horizontal axis
  const auto dims = g.dims();
  const int mid_side = dims[side] / 2, mid_z = dims[2] / 2;
  // (along the slab axis, along the other horizontal axis, up), in cell units.
  auto at = [&](double along, double across, double up) {
    Vec3 ijk;
    ijk[axis] = along;
    ijk[side] = across;
    ijk[2] = up;
    return grid_point(g, ijk.x(), ijk.y(), ijk.z());
  };
  // The floor: 0.2 mm below the lowest large spheres.
  s.walls = {scenes::floor_wall(at(0, 0, mid_z - 1).z() - 2.7e-3)};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uv(-0.3, 0.3), uw(-60.0, 60.0);
  auto place = [&](int species, const Vec3& x, bool still) {
    Vec3 v(uv(rng), uv(rng), -0.3);
    if (still) v.x() = v.y() = 0.0;
    s.particles.push_back(scenes::particle(species, x, v, Vec3(uw(rng), uw(rng), uw(rng))));
  };
  // Large spheres (5 mm) on the 3x3x3 lattice of cell corners around the cut (0.56 mm gaps).
  // Corners in the middle plane lie on the cut, where 4 cells of each side meet.
  for (int a = -1; a <= 1; ++a)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        place(1, at(cut + a, mid_side + j, mid_z + k), (a + j + k + 3) % 2 == 0);
  // Small spheres (2 mm) at the centres of the cell faces lying in the cut plane.
  for (int j = -1; j <= 0; ++j)
    for (int k = -1; k <= 0; ++k) place(0, at(cut, mid_side + j + 0.5, mid_z + k + 0.5), true);
  // A chain of small spheres across the cut on the lowest corner level, 4 cells to the side of
  // the lattice: the middle one on a corner on the cut, the others spaced 2.1 mm along the slab
  // axis, shifted sideways for oblique, frictional hits, and moving towards the middle one.
  const double e = g.cell_edge()[axis];
  for (int q = -2; q <= 2; ++q) {
    Vec3 x = at(cut + q * 2.1e-3 / e, mid_side + 4, mid_z - 1);
    x[side] += 0.3e-3 * q;
    Vec3 v = Vec3::Zero();
    v[axis] = q < 0 ? 0.4 : (q > 0 ? -0.4 : 0.0);
    s.particles.push_back(scenes::particle(0, x, v, Vec3(0, 0, 30.0 * q)));
  }
  const LockstepResult r = run_lockstep(s, 12000, 1000);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, static_cast<std::int64_t>(s.particles.size()));
  if (world_size() > 1) EXPECT_GT(r.max_ghosts, 0) << "the lattice must straddle a rank cut";
  EXPECT_GT(r.max_pair_contacts, 10) << "the particles should pile up";
}

// 4. Every particle in one cell: the last cell layer of rank 0, so on 4 ranks rank 1 owns the
// neighbouring layer (it holds ghosts but no particles until one migrates to it) and ranks 2 and 3
// hold nothing at all. Thirteen small spheres (a 3x3 layer with four in its hollows) drop onto a
// floor through the cell's bottom face and rest on each other; one is pushed across the cut.
// Fails (or hangs, caught by the ctest timeout) if a collective or a halo exchange mishandles an
// empty rank or an empty message, or for the reasons of test 1.
Scene all_in_one_cell() {
  Scene s = scenes::paper_scene(1e-5, 1.0);
  s.name = "all-in-one-cell";
  s.gravity = Vec3(0, 0, -9.81);
  const Decomposition dec = decomposition_of(s);
  const CellGrid& g = dec.grid();
  const auto dims = g.dims();
  int axis = dims[1] > dims[0] ? 1 : 0;
  // The last layer of rank 0 on 4 ranks (layer * 4 / dims < 1).
  const int last0 = (dims[axis] - 1) / 4;
  std::array<int, 3> cell{dims[0] / 2, dims[1] / 2, dims[2] / 2};
  cell[axis] = last0;
  const Vec3 corner = grid_point(g, cell[0], cell[1], cell[2]);
  const Vec3 centre = grid_point(g, cell[0] + 0.5, cell[1] + 0.5, cell[2] + 0.5);
  s.walls = {scenes::floor_wall(corner.z())};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uv(-0.05, 0.05), uw(-20.0, 20.0);
  const double pitch = 2.02e-3;
  auto add = [&](double dx, double dy, double z, const Vec3& v) {
    const Vec3 x(centre.x() + dx, centre.y() + dy, corner.z() + z);
    s.particles.push_back(scenes::particle(0, x, v, Vec3(uw(rng), uw(rng), uw(rng))));
  };
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b) add(a * pitch, b * pitch, 1.05e-3, Vec3(uv(rng), uv(rng), 0.0));
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      Vec3 v(uv(rng), uv(rng), 0.0);
      if (a == 1 && b == 1) v[axis] = 0.2; // rolls off towards the next layer
      add((a - 0.5) * pitch, (b - 0.5) * pitch, 2.5e-3, v);
    }
  for (const ParticleSpec& ps : s.particles)
    if (g.index(g.coords(ps.position)) != g.index(cell))
      throw std::logic_error("all_in_one_cell: a particle is outside the cell");
  return s;
}

TEST(Determinism, AllInOneCell) {
  const LockstepResult r = run_lockstep(all_in_one_cell(), 6000, 500);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 13);
  if (world_size() == 4) EXPECT_GT(r.max_ghosts, 0) << "rank 1 should see the cell as ghosts";
  EXPECT_GE(r.max_pair_contacts, 4) << "the particles should rest on each other";
}

// 4b. The same with METIS asked to repartition at every check: thirteen particles in one cell
// cannot be shared by 2-4 ranks, so METIS may leave parts empty or return nothing better. Fails
// on a hang, a crash, a lost particle or any difference from the 1-rank run.
TEST(Rebalance, AllInOneCell) {
  Scene s = all_in_one_cell();
  s.balance.method = BalanceMethod::Metis;
  s.balance.threshold = 1.0;
  s.balance.check_every = 250;
  s.balance.min_interval = 250;
  s.balance.cost_check = false;
  const LockstepResult r = run_lockstep(s, 3000, 500);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 13);
}

// 6. Rebalancing moves ownership only. An off-axis stream fills the cone, so on every rank
// count above one the static slabs leave the work on one side; the balancer checks every 500
// steps and repartitions with METIS (relabelled to overlap the old map) whenever the imbalance
// passes 1.0. Fails if a map change loses, duplicates or misfiles a particle or its contact
// history, if ranks install different maps, or if no rebalance happens at all (asserted: a
// test that never rebalanced would prove nothing).
Scene off_axis_fill(const char* name, BalanceMethod method) {
  Scene s = hopper_scene(name, 1e-5);
  s.feed.enabled = true;
  s.feed.shape = InletShape::Circle;
  s.feed.center = Vec3(0.018, 0.01, 0.062);
  s.feed.diameter = 0.02;
  s.feed.region_height = 0.02;
  s.feed.mass_rate = 0.1;
  s.feed.velocity = Vec3(0, 0, -1.5);
  s.feed.interval = 0.002;
  s.feed.target_count = 300;
  s.feed.max_attempts = 50;
  s.balance.method = method;
  s.balance.threshold = 1.0;
  s.balance.check_every = 500;
  s.balance.min_interval = 1000;
  s.balance.cost_check = false; // 300 particles: a rebalance would not pay for itself
  return s;
}

TEST(Rebalance, MetisFill) {
  const LockstepResult r =
      run_lockstep(off_axis_fill("rebalance-metis", BalanceMethod::Metis), 12000, 1000);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 300) << "the feed should reach its target count";
  if (world_size() > 1) {
    EXPECT_GE(r.rebalances, 1) << "the off-axis fill should have been rebalanced";
    EXPECT_GT(r.rank_changes, 0) << "particles must migrate between ranks";
  }
}

// 6b. The same with the space-filling-curve partitioner, onto a settled packed bed, so the
// repartition moves long-lived contacts with their Mindlin and rolling history.
TEST(Rebalance, SfcOntoBed) {
  Scene s = off_axis_fill("rebalance-sfc", BalanceMethod::Sfc);
  s.pack.enabled = true;
  s.pack.count = 500;
  s.pack.lo = Vec3(0.0, -0.03, 0.0);
  s.pack.hi = Vec3(0.035, 0.03, 0.05);
  s.pack.max_attempts = 1000;
  s.feed.start_time = 0.03;
  s.feed.target_count = 150;
  const LockstepResult r = run_lockstep(s, 9000, 1000);
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 650);
  if (world_size() > 1) EXPECT_GE(r.rebalances, 1) << "the one-sided bed should be rebalanced";
}

// 6c. A new map that gives ranks neighbours they did not have: the x slabs are replaced by
// quadrants of the (x, y) plane mid-run, so on 3 and 4 ranks rank 0 now borders ranks it never
// exchanged ghosts with. The halo must rebuild its neighbour list and message pattern from the
// new map (indexing send buffers by the old list writes past their end). Fails on any
// difference from the 1-rank run, a lost particle, or a hang (ctest timeout).
TEST(Rebalance, NewNeighbourRanks) {
  Scene s = hopper_scene("new-neighbour-ranks", 2e-5);
  s.pack.enabled = true;
  s.pack.count = 800;
  s.pack.lo = Vec3(-0.045, -0.045, 0.0);
  s.pack.hi = Vec3(0.045, 0.045, 0.05);
  s.pack.max_attempts = 1000;
  std::vector<int> before, after;
  const LockstepResult r = run_lockstep(s, 4000, 1000, [&](Simulation& par, std::int64_t done) {
    if (done != 1000) return;
    const CellGrid& g = par.decomposition().grid();
    const int n = par.comm().size();
    before = par.decomposition().neighbor_ranks(par.comm().rank());
    std::vector<int> owner(static_cast<std::size_t>(g.n_cells()));
    for (CellIndex c = 0; c < g.n_cells(); ++c) {
      const auto ijk = g.coords_of(c);
      const int qx = 2 * ijk[0] >= g.dims()[0] ? 1 : 0, qy = 2 * ijk[1] >= g.dims()[1] ? 1 : 0;
      owner[static_cast<std::size_t>(c)] = (qx + 2 * qy) % n; // quadrants, ranks reused if n < 4
    }
    par.set_cell_owners(owner);
    after = par.decomposition().neighbor_ranks(par.comm().rank());
  });
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_EQ(r.particles, 800);
  if (world_size() >= 3 && world_rank() == 0) {
    bool gained = false;
    for (int q : after)
      gained = gained || std::find(before.begin(), before.end(), q) == before.end();
    EXPECT_TRUE(gained) << "rank 0 should have gained a neighbour rank with the quadrant map";
  }
  if (world_size() > 1) EXPECT_GT(r.rank_changes, 0) << "the new map must move particles";
}

// Runs 20 steps of the scene; true when they end in a LostParticleError (its text in `message`),
// any other error's text in `other`.
bool run_until_lost(const Scene& s, const Comm& comm, std::string& message, std::string& other) {
  try {
    Simulation sim(s, comm);
    sim.run_steps(20);
  } catch (const LostParticleError& e) {
    message = e.what();
    return true;
  } catch (const std::exception& e) {
    other = e.what();
  }
  return false;
}

// 5. The loss error: one particle launched so fast it crosses seven cells in its first step
// (across the x = 0 cut of 2 and 4 ranks). At the next rebuild the loss check must stop the
// run on every rank (a rank that did not throw would hang in its next collective), with the
// owning rank's message naming the particle id and saying it "crossed" cells, and the other ranks'
// messages empty. The message must equal the 1-rank run's (same state, same words).
TEST(LossError, FastParticleCrossesCells) {
  Scene s = scenes::paper_scene(1e-5, 1.0);
  s.name = "loss";
  for (int q = 0; q < 6; ++q)
    s.particles.push_back(scenes::particle(0, Vec3(-0.06 + 0.025 * q, 0.01, 0.0)));
  const ParticleId lost = 6;
  // 4000 m/s * 1e-5 s = 40 mm, seven cells of 5.6 mm, in the first step.
  s.particles.push_back(scenes::particle(1, Vec3(-0.015, -0.0101, 0.0031), Vec3(4000, 0, 0)));
  const Decomposition dec = decomposition_of(s);
  const int owner = dec.owner(dec.grid().index(dec.grid().coords(s.particles[lost].position)));

  const Comm world(MPI_COMM_WORLD);
  RankZeroComm solo;
  auto run = [&](const Comm& comm, std::string& message, std::string& other) {
    return run_until_lost(s, comm, message, other);
  };
  std::string message, other;
  const bool caught = run(world, message, other);
  const std::vector<int> caught_all = world.all_gather(caught ? 1 : 0);
  std::vector<char> mine(message.begin(), message.end());
  const std::vector<int> lengths = world.all_gather(static_cast<int>(mine.size()));
  const std::vector<char> texts = world.all_gather_v(mine);

  std::string ref_message, ref_other;
  bool ref_caught = false;
  if (solo.here()) ref_caught = run(Comm(solo.get()), ref_message, ref_other);
  idle_barrier(MPI_COMM_WORLD);

  EXPECT_TRUE(other.empty()) << "unexpected error: " << other;
  std::size_t off = 0;
  for (int r = 0; r < world.size(); ++r) {
    const std::string text(texts.begin() + static_cast<long>(off),
                           texts.begin() + static_cast<long>(off + lengths[r]));
    off += static_cast<std::size_t>(lengths[r]);
    EXPECT_EQ(caught_all[r], 1) << "rank " << r << " did not get a LostParticleError";
    if (r == owner) {
      EXPECT_NE(text.find("particle id " + std::to_string(lost) + " "), std::string::npos)
          << "rank " << r << " message: " << text;
      EXPECT_NE(text.find("crossed"), std::string::npos) << "rank " << r << " message: " << text;
      std::size_t n_lost = 0;
      for (auto p = text.find("lost "); p != std::string::npos; p = text.find("lost ", p + 1))
        ++n_lost;
      EXPECT_EQ(n_lost, 1u) << "only one particle is lost; message: " << text;
      if (solo.here()) {
        EXPECT_TRUE(ref_caught) << "the 1-rank reference did not throw: " << ref_other;
        EXPECT_EQ(text, ref_message) << "the message differs from the 1-rank run's";
      }
      if (world.is_root())
        std::printf("[loss] %d ranks, rank %d: %s", world.size(), r, text.c_str());
    } else {
      EXPECT_TRUE(text.empty()) << "rank " << r << " does not own the particle but says: " << text;
    }
  }
}

// The same jump among enough still particles that a full rebuild is not chosen for the many
// movers alone: the jump must still reach the loss check (a re-listing of the movers takes only
// a particle that stayed within one cell of its reference; on one rank every cell is interior).
TEST(LossError, FastParticleCrossesCellsAmongStillOnes) {
  Scene s = scenes::paper_scene(1e-5, 1.0);
  s.name = "loss-bed";
  for (int q = 0; q < 8; ++q)
    for (int k = 0; k < 8; ++k)
      s.particles.push_back(
          scenes::particle(0, Vec3(-0.06 + 0.015 * q, 0.03 + 0.004 * (k % 2), 0.01 + 0.01 * k)));
  const auto lost = static_cast<ParticleId>(s.particles.size());
  s.particles.push_back(scenes::particle(1, Vec3(-0.015, -0.0101, 0.0031), Vec3(4000, 0, 0)));
  const Comm world(MPI_COMM_WORLD);
  std::string message, other;
  const bool caught = run_until_lost(s, world, message, other);
  EXPECT_TRUE(other.empty()) << "unexpected error: " << other;
  const std::vector<int> caught_all = world.all_gather(caught ? 1 : 0);
  for (int r = 0; r < world.size(); ++r)
    EXPECT_EQ(caught_all[r], 1) << "rank " << r << " did not get a LostParticleError";
  // Caught at its jump (7 cells in the first step), not later when it leaves the domain.
  const bool names =
      message.find("particle id " + std::to_string(lost) + " at step 0:") != std::string::npos &&
      message.find("crossed 7 cells") != std::string::npos;
  if (!message.empty()) EXPECT_TRUE(names) << message;
  const std::vector<int> named = world.all_gather(names ? 1 : 0);
  int named_by = 0;
  for (int n : named) named_by += n;
  EXPECT_EQ(named_by, 1) << "exactly the owner names the lost particle";
}
