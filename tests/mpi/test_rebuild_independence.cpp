// Results do not depend on when the neighbour lists are rebuilt or on how the pair pass is
// computed: only touching pairs enter the sums, in partner-id order, and history travels by
// partner id. So the same pour onto a bed, run with skins of 0.1, 0.25, 0.5 and 1.0 mm (from a
// rebuild every step or two to one every few dozen, with feed events joining the lists in
// between), with only the movers re-listed or every list update a full rebuild, and with the
// scalar and the 4-wide SIMD pair pass, must end in exactly the same bits
// on any number of ranks. A contact missed between rebuilds, a history lost or misfiled when a
// feed event joins the lists, or a lane of the SIMD pass that rounds differently would each
// show here as a difference, and so would a re-listing that misses a mover's partner or gives
// a re-listed contact the wrong history.
#include "segdem/simulation.hpp"
#include "state_compare.hpp"
#include "test_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <mpi.h>
#include <string>

using namespace segdem;
using segdem::test::StateRecord;

namespace {

// A small bed packed in a closed cone, then a stream fed onto it while it settles.
Scene pour_scene(double skin) {
  Scene s = scenes::paper_scene(2e-5, 1.0);
  s.name = "pour";
  s.seed = 8; // a pour whose 2-rank run hands a mover on the cone over (checked below)
  s.domain_lo = Vec3(-0.05, -0.05, -0.005);
  s.domain_hi = Vec3(0.05, 0.05, 0.09);
  s.gravity = Vec3(0, 0, -9.81);
  ConeWall c;
  c.bottom_center = Vec3(0, 0, 0);
  c.axis = Vec3(0, 0, 1);
  c.bottom_radius = 0.01;
  c.top_radius = 0.045;
  c.height = 0.08;
  WallSpec cone;
  cone.name = "cone";
  cone.shape = c;
  PlaneWall plate;
  plate.point = Vec3(0, 0, 0);
  plate.normal = Vec3(0, 0, 1);
  plate.outer_radius = 0.012;
  WallSpec bottom;
  bottom.name = "plate";
  bottom.shape = plate;
  s.walls = {cone, bottom};
  s.pack.enabled = true;
  s.pack.count = 500;
  s.pack.lo = Vec3(-0.04, -0.04, 0.0);
  s.pack.hi = Vec3(0.04, 0.04, 0.05);
  s.pack.max_attempts = 1000;
  s.feed.enabled = true;
  s.feed.shape = InletShape::Circle;
  s.feed.center = Vec3(0, 0, 0.07);
  s.feed.diameter = 0.03;
  s.feed.region_height = 0.015;
  s.feed.mass_rate = 0.05;
  s.feed.velocity = Vec3(0, 0, -1.0);
  s.feed.start_time = 0.02;
  s.feed.interval = 0.002;
  s.feed.target_count = 150;
  s.feed.max_attempts = 50;
  s.neighbor.skin = skin;
  // The smallest cells (largest diameter + skin), so that the cap on a fast particle's
  // allowance follows the skin and the skins rebuild on very different schedules.
  s.neighbor.cell_size = 0.005 + skin;
  return s;
}

struct Outcome {
  std::vector<StateRecord> state;
  std::int64_t rebuilds = 0, relists = 0, list_insertions = 0, pair_contacts = 0, copies = 0;
  std::int64_t handovers = 0, handed_pairs = 0, handed_walls = 0, owners_learned = 0;
};

void count_handovers(const Comm& world, const Simulation& sim, Outcome& o) {
  o.handovers = world.sum(sim.handovers_at_relists());
  o.handed_pairs = world.sum(sim.pair_history_handed_over());
  o.handed_walls = world.sum(sim.wall_history_handed_over());
  o.owners_learned = world.sum(sim.new_owners_learned());
}

Outcome run(double skin, const char* kernel, std::int64_t steps, bool relisting = true) {
  const Comm world(MPI_COMM_WORLD);
  Simulation sim(pour_scene(skin), world);
  select_pair_kernel(sim, kernel, false);
  sim.set_relisting(relisting);
  sim.set_check_copies(true);           // after every re-listing
  sim.set_poison_unlisted_ghosts(true); // unlisted copies are NaN until a full refresh
  sim.run_steps(steps);
  Outcome o;
  o.state = segdem::test::gather_sorted(world, sim.particles());
  o.rebuilds = sim.rebuilds();
  o.relists = sim.relists();
  o.list_insertions = world.sum(sim.list_insertions());
  o.pair_contacts = sim.stats().pair_contacts;
  o.copies = world.sum(sim.copies_sent_at_relists());
  count_handovers(world, sim, o);
  if (world.is_root())
    std::printf("skin %.2f mm, %s pass: %zu particles, %lld rebuilds, %lld re-listings of the "
                "movers (%lld new ghost copies, %lld handovers with %lld pair and %lld wall "
                "history records), %lld feed events joined the lists, %lld pair contacts\n",
                skin * 1e3, kernel, o.state.size(), static_cast<long long>(o.rebuilds),
                static_cast<long long>(o.relists), static_cast<long long>(o.copies),
                static_cast<long long>(o.handovers), static_cast<long long>(o.handed_pairs),
                static_cast<long long>(o.handed_walls), static_cast<long long>(o.list_insertions),
                static_cast<long long>(o.pair_contacts));
  return o;
}

constexpr std::int64_t kSteps = 3500; // the feed starts at step 1000
// Long enough for the bed to settle into ~1,200 contacts, so that thousands of touching
// contacts of re-listed particles carry their history across a re-listing.
constexpr std::int64_t kSettledSteps = 12000;

TEST(RebuildIndependence, SkinsGiveIdenticalBits) {
  const Outcome ref = run(0.5e-3, "scalar", kSteps);
  ASSERT_GT(ref.state.size(), 500u) << "the feed should have added particles";
  ASSERT_GT(ref.pair_contacts, 20) << "the pour should be in contact";
  std::int64_t most = 0, fewest = ref.rebuilds + ref.relists;
  for (double skin : {0.1e-3, 0.25e-3, 1.0e-3}) {
    const Outcome o = run(skin, "scalar", kSteps);
    EXPECT_EQ(segdem::test::first_difference(ref.state, o.state), "") << "skin " << skin;
    most = std::max(most, o.rebuilds + o.relists);
    fewest = std::min(fewest, o.rebuilds + o.relists);
  }
  EXPECT_GT(most, 2 * fewest) << "the skins should rebuild on very different schedules";
  EXPECT_GT(ref.list_insertions, 0) << "feed events should join the lists without a rebuild";
}

// The falling stream and the creeping bed are re-listed mover by mover; with re-listing off
// every one of those list updates is a full rebuild (re-sort, migration, new halo). Same bits,
// on any rank count. On several ranks some movers come next to a rank that had no copy of
// them, which the re-listing sends.
TEST(RebuildIndependence, RelistingTheMoversGivesIdenticalBits) {
  const Outcome full = run(0.5e-3, "scalar", kSettledSteps, false);
  const Outcome relisted = run(0.5e-3, "scalar", kSettledSteps, true);
  EXPECT_EQ(full.relists, 0);
  EXPECT_GT(relisted.relists, 10) << "the stream should be re-listed mover by mover";
  EXPECT_LT(relisted.rebuilds, full.rebuilds);
  EXPECT_EQ(segdem::test::first_difference(full.state, relisted.state), "");
  EXPECT_EQ(full.pair_contacts, relisted.pair_contacts);
  EXPECT_GT(relisted.pair_contacts, 1000) << "the bed should have settled into contact";
  if (Comm(MPI_COMM_WORLD).size() > 1) {
    EXPECT_GT(relisted.copies, 0) << "a mover should have come next to another rank";
    if (Comm(MPI_COMM_WORLD).size() == 2) { // (the two x halves: the bed settles across x = 0)
      EXPECT_GT(relisted.handed_pairs, 0) << "a mover in contact should have changed owner";
      EXPECT_GT(relisted.handed_walls, 0) << "a mover on the cone should have changed owner";
    }
    EXPECT_GT(relisted.handovers, 0) << "a mover should have changed owner";
  }
}

// Small particles shot along x at a still lattice of large ones across the boundary between
// two ranks' x slabs: each comes next to the lattice's rank, which had no copy of it, while its
// own rank still owns it. The re-listing sends the copy there, where it is listed against the
// lattice; a copy not sent, or sent but not listed, would let the lattice miss the contact and
// end in other bits than with every list update a full rebuild.
// (Rank 0 owns the cells below x = 0.05, the others those above it in slabs one cell thick;
// 3 ranks run oversubscribed, for correctness only.)
Outcome shoot_across(const Comm& world, bool relisting) {
  Scene s = scenes::paper_scene(2e-5, 1.0);
  s.name = "shoot-across";
  s.domain_lo = Vec3(0, 0, 0);
  s.domain_hi = Vec3(0.1, 0.06, 0.03);
  s.neighbor.cell_size = 0.01;
  // Still particles out of the way, closer than the skin: the shots and their candidates are
  // few among each rank's (many movers at once, or a long unsorted tail, make a full rebuild).
  for (int ix = 0; ix < 42; ++ix)
    for (int iy = 0; iy < 7; ++iy)
      for (int iz = 0; iz < 11; ++iz)
        s.particles.push_back(scenes::particle(
            0, Vec3(0.002 + 0.0023 * ix, 0.042 + 0.0023 * iy, 0.003 + 0.0023 * iz)));
  for (int iy = 0; iy < 4; ++iy)
    for (int iz = 0; iz < 4; ++iz) {
      const double y = 0.006 + 0.006 * iy, z = 0.006 + 0.006 * iz;
      for (int ix = 0; ix < 3; ++ix) // the lattice, just beyond the middle
        s.particles.push_back(scenes::particle(1, Vec3(0.0525 + 0.0055 * ix, y, z)));
      s.particles.push_back( // the shots, at 1.5 m/s, slightly off the lattice's rows
          scenes::particle(0, Vec3(0.03, y + 0.0007, z - 0.0004), Vec3(1.5, 0, 0)));
    }
  Simulation sim(s, world);
  const CellGrid& g = sim.decomposition().grid();
  std::vector<int> owner(static_cast<std::size_t>(g.n_cells()));
  for (CellIndex c = 0; c < g.n_cells(); ++c) { // rank 0 below x = 0.05, the others above
    const int ix = g.coords_of(c)[0];
    owner[static_cast<std::size_t>(c)] =
        ix < 5 || world.size() == 1 ? 0 : 1 + (ix - 5) % (world.size() - 1);
  }
  sim.set_cell_owners(owner);
  select_pair_kernel(sim, "scalar", false);
  sim.set_relisting(relisting);
  sim.set_check_copies(true);           // after every re-listing
  sim.set_poison_unlisted_ghosts(true); // unlisted copies are NaN until a full refresh
  sim.run_steps(1500);                  // the shots reach the lattice after about 800 steps
  Outcome o;
  o.state = segdem::test::gather_sorted(world, sim.particles());
  o.rebuilds = sim.rebuilds();
  o.relists = sim.relists();
  o.copies = world.sum(sim.copies_sent_at_relists());
  if (world.is_root())
    std::printf("shots across, re-listing %s: %lld rebuilds, %lld re-listings of the movers "
                "(%lld new ghost copies)\n",
                relisting ? "on" : "off", static_cast<long long>(o.rebuilds),
                static_cast<long long>(o.relists), static_cast<long long>(o.copies));
  return o;
}

TEST(RebuildIndependence, MoversComingNextToAnotherRankAreSentThere) {
  const Comm world(MPI_COMM_WORLD);
  const Outcome full = shoot_across(world, false), relisted = shoot_across(world, true);
  EXPECT_EQ(segdem::test::first_difference(full.state, relisted.state), "");
  EXPECT_GT(relisted.relists, 5);
  if (world.size() > 1)
    EXPECT_GT(relisted.copies, 8) << "each shot needs a copy on the lattice's rank";
  // The shots hit: the lattice moved.
  double lattice_speed = 0;
  for (const StateRecord& r : relisted.state)
    if (r.species == 1) lattice_speed = std::max(lattice_speed, std::hypot(r.v[0], r.v[1], r.v[2]));
  EXPECT_GT(lattice_speed, 0.05) << "the shots should have hit the lattice";
}

// Rows of four small spheres, squeezed across a channel between two side walls so that they
// press on each other, slide along x on the floor across the boundary between two ranks' x
// slabs: at a re-listing each sphere is handed to the rank whose cell it came into, with the
// history of its contacts with the floor, the side walls and its neighbours. Walls without
// friction keep the rows together (the floor holds them in z, the squeeze in y, nothing pulls
// them apart in x); neighbours spin against each other about x, so their contacts hold
// tangential history (the walls' history, zero here, is checked by the pour above, where
// handed particles also leave walls with friction). A record
// lost or misfiled, a copy left stale or the halo plan out of step would end in other bits than
// with every list update a full rebuild (and the copies are checked against a rebuild's after
// every re-listing). Still spheres on the floor away from the channel keep the re-listed
// candidates a small part of each rank's (a long unsorted tail of them makes a full rebuild). With
// 3 or 4 ranks (oversubscribed, correctness only) the others own the cells beyond y = 0.02, next to
// the rows' path on both sides of x = 0.05: they hold copies of the rows and learn the new owner.
Outcome slide_across(const Comm& world, bool relisting) {
  Scene s = scenes::paper_scene(2e-5, 1.0);
  s.name = "slide-across";
  s.gravity = Vec3(0, 0, -9.81);
  s.domain_lo = Vec3(0, 0, 0);
  s.domain_hi = Vec3(0.1, 0.12, 0.03);
  s.neighbor.cell_size = 0.01;
  s.contact.mu_pw = 0;
  const double r = 0.001, squeeze = 1e-7; // species 0; overlap of each contact across the row
  const double y0 = 0.004, width = 8 * r - 5 * squeeze;
  const auto plane = [](const char* name, const Vec3& point, const Vec3& normal, double extent) {
    PlaneWall pl;
    pl.point = point;
    pl.normal = normal;
    pl.outer_radius = extent;
    WallSpec w;
    w.name = name;
    w.shape = pl;
    return w;
  };
  s.walls = {plane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1), 1e9),
             plane("side-1", Vec3(0.05, y0, 0), Vec3(0, 1, 0), 0.03),
             plane("side-2", Vec3(0.05, y0 + width, 0), Vec3(0, -1, 0), 0.03)};
  for (int ix = 0; ix < 43; ++ix)
    for (int iy = 0; iy < 27; ++iy)
      s.particles.push_back(scenes::particle(0, Vec3(0.0015 + 0.0023 * ix, 0.06 + 0.0022 * iy, r)));
  for (int ix = 0; ix < 7; ++ix) // beside the channel, clear of the side walls
    for (int iy = 0; iy < 8; ++iy)
      for (double x0 : {0.0015, 0.0835})
        s.particles.push_back(scenes::particle(0, Vec3(x0 + 0.0023 * ix, 0.0015 + 0.0022 * iy, r)));
  constexpr int kRows = 3;
  for (int k = 0; k < kRows; ++k)
    for (int j = 0; j < 4; ++j) {
      const double y = y0 + r - squeeze + j * (2 * r - squeeze);
      s.particles.push_back(scenes::particle(0, Vec3(0.040 + 0.003 * k, y, r), Vec3(0.6, 0, 0),
                                             Vec3(j % 2 == 0 ? 50.0 : -50.0, 0, 0)));
    }
  Simulation sim(s, world);
  const CellGrid& g = sim.decomposition().grid();
  std::vector<int> owner(static_cast<std::size_t>(g.n_cells()));
  for (CellIndex c = 0; c < g.n_cells(); ++c) { // rank 0 below x = 0.05, rank 1 above
    const auto cell = g.coords_of(c);
    int o = world.size() == 1 || cell[0] < 5 ? 0 : 1;
    if (world.size() > 2 && cell[1] >= 2) o = 2 + cell[0] % (world.size() - 2); // y >= 0.02
    owner[static_cast<std::size_t>(c)] = o;
  }
  sim.set_cell_owners(owner);
  select_pair_kernel(sim, "scalar", false);
  sim.set_relisting(relisting);
  sim.set_check_copies(true);           // after every re-listing
  sim.set_poison_unlisted_ghosts(true); // unlisted copies are NaN until a full refresh
  sim.run_steps(1500);                  // they cross x = 0.05 after about 400 steps
  Outcome o;
  o.state = segdem::test::gather_sorted(world, sim.particles());
  o.rebuilds = sim.rebuilds();
  o.relists = sim.relists();
  o.pair_contacts = sim.stats().pair_contacts;
  count_handovers(world, sim, o);
  if (world.is_root())
    std::printf("rows across, re-listing %s: %lld rebuilds, %lld re-listings of the movers "
                "(%lld handovers with %lld pair and %lld wall history records; %lld copies "
                "learned a new owner), %lld pair contacts\n",
                relisting ? "on" : "off", static_cast<long long>(o.rebuilds),
                static_cast<long long>(o.relists), static_cast<long long>(o.handovers),
                static_cast<long long>(o.handed_pairs), static_cast<long long>(o.handed_walls),
                static_cast<long long>(o.owners_learned), static_cast<long long>(o.pair_contacts));
  return o;
}

TEST(RebuildIndependence, ParticlesHandedToAnotherRankKeepTheirHistory) {
  const Comm world(MPI_COMM_WORLD);
  const Outcome full = slide_across(world, false), handed = slide_across(world, true);
  EXPECT_EQ(segdem::test::first_difference(full.state, handed.state), "");
  EXPECT_EQ(handed.pair_contacts, 3 * 3) << "the rows should still press on each other";
  double x_min = 1;
  for (const StateRecord& rec : handed.state)
    if (rec.v[0] > 0.1) x_min = std::min(x_min, rec.x[0]);
  EXPECT_GT(x_min, 0.052) << "every row should have crossed x = 0.05, still sliding";
  if (world.size() == 2) {
    EXPECT_EQ(handed.handovers, 3 * 4) << "each sphere should be handed over at a re-listing";
    // Per row: 3 contacts between neighbours (a record for each end), 4 on the floor, 2 on
    // the side walls.
    EXPECT_EQ(handed.handed_pairs, 3 * 6) << "with the history of its contacts";
    EXPECT_EQ(handed.handed_walls, 3 * 6);
  }
  if (world.size() > 2) { // (some rows cross at a full rebuild that another rank asked for)
    EXPECT_GT(handed.handovers, 4);
    EXPECT_GT(handed.handed_pairs, 4);
    EXPECT_GT(handed.owners_learned, 0) << "the other ranks hold copies and learn the new owner";
  }
  if (world.size() > 1) EXPECT_LT(handed.rebuilds, full.rebuilds);
}

TEST(RebuildIndependence, ScalarAndSimdPassesGiveIdenticalBits) {
  std::string note;
  if (choose_pair_kernel(true, note) != PairKernel::Simd4) {
    // Not a skip: on a machine without the SIMD pass there is one pass, and it must be chosen.
    Simulation sim(pour_scene(0.5e-3), Comm(MPI_COMM_WORLD));
    EXPECT_EQ(sim.pair_kernel(), PairKernel::Scalar) << note;
    return;
  }
  const Outcome scalar = run(0.5e-3, "scalar", kSteps);
  const Outcome simd = run(0.5e-3, "simd", kSteps);
  EXPECT_EQ(segdem::test::first_difference(scalar.state, simd.state), "");
}

} // namespace
