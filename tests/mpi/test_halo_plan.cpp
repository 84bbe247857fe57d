// The halo plan against brute force. Every rank generates the same random particle cloud and the
// same random cell -> rank map from a fixed seed, keeps the particles of its own cells as owned,
// and runs Halo::rebuild. The ghosts a rank receives must be exactly the particles lying in
// cells owned by another rank that touch (share a face, edge or corner with) one of its own
// cells: each once, with the owner's bits. A following Halo::refresh must then deliver the
// owners' new positions, velocities, spins and contact counts to exactly those ghosts, and a
// listed refresh after Halo::select to exactly the selected ones.
//
// Can fail by a ghost missing (a cross-rank contact would be computed on one side only), an
// extra or duplicated ghost (a pair counted twice, wrong neighbour list), ghost data differing
// from the owner's, the refresh writing values into the wrong ghost slots (plan order not the
// receive order), or the neighbour-rank list differing from the map. Random maps (not only slabs)
// make ranks meet at edges and corners, and ranks that own no cell at all must still work.
#include "segdem/parallel/comm.hpp"
#include "segdem/parallel/decomposition.hpp"
#include "segdem/parallel/halo.hpp"
#include "segdem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <mpi.h>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace segdem;

namespace {

struct Cloud {
  std::vector<Vec3> x, v, w;
  std::vector<int> species;
  std::vector<double> radius, mass;
  std::size_t size() const { return x.size(); }
};

// Uniform in the grid's box, with a quarter of the coordinates snapped onto cell planes
// (including both outer faces), so many points sit on faces, edges and corners.
Cloud make_cloud(const CellGrid& g, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Cloud c;
  const auto dims = g.dims();
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) {
      const double span = g.cell_edge()[d] * dims[d];
      if (u(rng) < 0.25) {
        const int plane = static_cast<int>(u(rng) * (dims[d] + 1)) % (dims[d] + 1);
        x[d] = g.lo()[d] + plane * g.cell_edge()[d];
      } else {
        x[d] = g.lo()[d] + u(rng) * span;
      }
    }
    c.x.push_back(x);
    c.v.push_back(Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    c.w.push_back(Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 100.0);
    c.species.push_back(static_cast<int>(k % 2));
    c.radius.push_back(1e-3 * (1.0 + u(rng)));
    c.mass.push_back(1e-6 * (1.0 + u(rng)));
  }
  return c;
}

enum class MapKind { Uniform, LastRankEmpty, OnlyRankZero, Blocks };

std::vector<int> make_owner(const CellGrid& g, int n_ranks, MapKind kind, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> owner(static_cast<std::size_t>(g.n_cells()), 0);
  const int usable = kind == MapKind::LastRankEmpty && n_ranks > 1 ? n_ranks - 1 : n_ranks;
  std::uniform_int_distribution<int> pick(0, usable - 1);
  for (CellIndex i = 0; i < g.n_cells(); ++i) {
    int o = 0;
    if (kind == MapKind::Uniform || kind == MapKind::LastRankEmpty) o = pick(rng);
    if (kind == MapKind::Blocks) {
      // Octants of the grid, each to a random rank: ranks meet on planes, lines and a point.
      const auto c = g.coords_of(i);
      const auto dims = g.dims();
      const int oct = (2 * c[0] >= dims[0] ? 1 : 0) + (2 * c[1] >= dims[1] ? 2 : 0) +
                      (2 * c[2] >= dims[2] ? 4 : 0);
      std::mt19937_64 orng(seed * 31 + static_cast<std::uint64_t>(oct));
      o = static_cast<int>(orng() % static_cast<std::uint64_t>(n_ranks));
    }
    owner[static_cast<std::size_t>(i)] = o;
  }
  return owner;
}

// What refresh must deliver: new moving fields as a function of the cloud index alone.
Vec3 moved_x(const Cloud& c, std::size_t k) {
  return c.x[k] + Vec3(1e-5 * static_cast<double>(k % 5), -2e-5, 3e-6 * static_cast<double>(k % 3));
}
Vec3 moved_v(const Cloud& c, std::size_t k) {
  return c.v[k] * 0.5 + Vec3(0, 0, 1);
}
Vec3 moved_w(const Cloud& c, std::size_t k) {
  return -c.w[k];
}
int moved_contacts(std::size_t k) {
  return static_cast<int>(k % 7);
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

bool adjacent(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  for (int d = 0; d < 3; ++d)
    if (std::abs(a[d] - b[d]) > 1) return false;
  return true;
}

// Everything this rank found wrong in one trial (empty: all good).
std::string check_trial(const Comm& comm, const CellGrid& g, const Cloud& cloud,
                        const std::vector<int>& owner_map) {
  std::ostringstream bad;
  const int me = comm.rank();
  const Decomposition dec(g, owner_map, comm.size());
  std::vector<std::array<int, 3>> cell(cloud.size());
  std::vector<int> owner(cloud.size());
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    cell[k] = g.coords(cloud.x[k]);
    if (!g.inside(cell[k])) {
      bad << "cloud point " << k << " is binned outside the grid\n";
      return bad.str();
    }
    owner[k] = dec.owner(g.index(cell[k]));
  }

  // Brute force: my cells, the ranks next to them, and the ghosts I must receive.
  std::vector<std::array<int, 3>> mine;
  for (CellIndex i = 0; i < g.n_cells(); ++i)
    if (dec.owner(i) == me) mine.push_back(g.coords_of(i));
  std::set<int> want_ranks;
  for (CellIndex i = 0; i < g.n_cells(); ++i) {
    if (dec.owner(i) == me) continue;
    const auto ci = g.coords_of(i);
    for (const auto& m : mine)
      if (adjacent(ci, m)) {
        want_ranks.insert(dec.owner(i));
        break;
      }
  }
  std::vector<ParticleId> want_ghosts;
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    if (owner[k] == me) continue;
    for (const auto& m : mine)
      if (adjacent(cell[k], m)) {
        want_ghosts.push_back(static_cast<ParticleId>(k));
        break;
      }
  }

  // My owned particles, in a rank-specific shuffled order (the plan must not rely on order).
  std::vector<std::size_t> owned;
  for (std::size_t k = 0; k < cloud.size(); ++k)
    if (owner[k] == me) owned.push_back(k);
  std::shuffle(owned.begin(), owned.end(), std::mt19937_64(1000 + static_cast<unsigned>(me)));
  Particles p;
  for (std::size_t k : owned) {
    p.push_back(static_cast<ParticleId>(k), cloud.species[k], cloud.radius[k], cloud.mass[k],
                cloud.x[k], cloud.v[k], cloud.w[k]);
    p.contacts.back() = static_cast<int>(k % 4);
  }
  p.n_owned = p.size();

  Halo halo(dec, me, GhostFields{true, true, true});
  halo.rebuild(comm, dec, p);

  const std::vector<int> got_ranks = halo.neighbor_ranks();
  if (got_ranks != std::vector<int>(want_ranks.begin(), want_ranks.end()))
    bad << "neighbour ranks differ from the brute-force set\n";
  if (p.n_owned != owned.size()) bad << "rebuild changed the owned count\n";
  for (std::size_t i = 0; i < p.n_owned && i < owned.size(); ++i)
    if (p.id[i] != static_cast<ParticleId>(owned[i])) bad << "rebuild reordered owned particles\n";

  std::vector<ParticleId> got_ghosts(p.id.begin() + static_cast<long>(p.n_owned), p.id.end());
  std::vector<ParticleId> sorted = got_ghosts;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    bad << "a ghost was received twice\n";
  if (sorted != want_ghosts) {
    std::vector<ParticleId> missing, extra;
    std::set_difference(want_ghosts.begin(), want_ghosts.end(), sorted.begin(), sorted.end(),
                        std::back_inserter(missing));
    std::set_difference(sorted.begin(), sorted.end(), want_ghosts.begin(), want_ghosts.end(),
                        std::back_inserter(extra));
    bad << "ghost set differs: " << missing.size() << " missing, " << extra.size() << " extra";
    if (!missing.empty()) bad << "; first missing id " << missing[0];
    if (!extra.empty()) bad << "; first extra id " << extra[0];
    bad << "\n";
  }
  if (halo.ghosts_received() != got_ghosts.size())
    bad << "ghosts_received() " << halo.ghosts_received() << " but " << got_ghosts.size()
        << " ghosts held\n";
  const std::int64_t sent = comm.sum(static_cast<std::int64_t>(halo.copies_sent()));
  const std::int64_t received = comm.sum(static_cast<std::int64_t>(halo.ghosts_received()));
  if (sent != received) bad << "copies sent " << sent << " != ghosts received " << received << "\n";

  int data_bad = 0;
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot) {
    const auto k = static_cast<std::size_t>(p.id[g_slot]);
    if (k >= cloud.size()) {
      ++data_bad;
      continue;
    }
    const bool ok = same_bits(p.x[g_slot], cloud.x[k]) && same_bits(p.v[g_slot], cloud.v[k]) &&
                    same_bits(p.omega[g_slot], cloud.w[k]) &&
                    p.species[g_slot] == cloud.species[k] &&
                    std::memcmp(&p.radius[g_slot], &cloud.radius[k], sizeof(double)) == 0 &&
                    std::memcmp(&p.mass[g_slot], &cloud.mass[k], sizeof(double)) == 0 &&
                    p.contacts[g_slot] == static_cast<int>(k % 4);
    if (!ok) ++data_bad;
  }
  if (data_bad > 0) bad << data_bad << " ghosts carry data differing from their owner's\n";

  // Refresh through the plan just built.
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const auto k = static_cast<std::size_t>(p.id[i]);
    p.x[i] = moved_x(cloud, k);
    p.v[i] = moved_v(cloud, k);
    p.omega[i] = moved_w(cloud, k);
    p.contacts[i] = moved_contacts(k);
  }
  halo.refresh(comm, p);
  int refresh_bad = 0;
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot) {
    const auto k = static_cast<std::size_t>(p.id[g_slot]);
    if (k >= cloud.size()) continue;
    if (!same_bits(p.x[g_slot], moved_x(cloud, k)) || !same_bits(p.v[g_slot], moved_v(cloud, k)) ||
        !same_bits(p.omega[g_slot], moved_w(cloud, k)) || p.contacts[g_slot] != moved_contacts(k))
      ++refresh_bad;
  }
  if (refresh_bad > 0) bad << refresh_bad << " ghosts hold wrong values after refresh\n";

  // A selection: each rank lists a different subset of its ghosts (by id and rank); a listed
  // refresh must bring the owners' newest values to exactly those and leave the others as the
  // full refresh left them, bit for bit.
  const auto is_listed = [&](ParticleId id) { return (id + static_cast<ParticleId>(me)) % 3 == 0; };
  std::vector<std::uint8_t> listed(p.size(), 0);
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot)
    listed[g_slot] = is_listed(p.id[g_slot]) ? 1 : 0;
  halo.select(comm, p, listed);
  if (!halo.selected()) bad << "select() left no selection\n";
  const auto later_x = [&](std::size_t k) -> Vec3 { return moved_x(cloud, k) * 3.0; };
  const auto later_v = [&](std::size_t k) -> Vec3 { return moved_v(cloud, k) - Vec3(1, 2, 3); };
  for (std::size_t i = 0; i < p.n_owned; ++i) {
    const auto k = static_cast<std::size_t>(p.id[i]);
    p.x[i] = later_x(k);
    p.v[i] = later_v(k);
    p.omega[i] = cloud.w[k];
    p.contacts[i] = moved_contacts(k) + 1;
  }
  halo.refresh_listed(comm, p);
  int listed_bad = 0, unlisted_bad = 0;
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot) {
    const auto k = static_cast<std::size_t>(p.id[g_slot]);
    if (k >= cloud.size()) continue;
    if (is_listed(p.id[g_slot])) {
      listed_bad += !same_bits(p.x[g_slot], later_x(k)) || !same_bits(p.v[g_slot], later_v(k)) ||
                    !same_bits(p.omega[g_slot], cloud.w[k]) ||
                    p.contacts[g_slot] != moved_contacts(k) + 1;
    } else {
      unlisted_bad += !same_bits(p.x[g_slot], moved_x(cloud, k)) ||
                      !same_bits(p.v[g_slot], moved_v(cloud, k)) ||
                      !same_bits(p.omega[g_slot], moved_w(cloud, k)) ||
                      p.contacts[g_slot] != moved_contacts(k);
    }
  }
  if (listed_bad > 0)
    bad << listed_bad << " listed ghosts hold wrong values after refresh_listed\n";
  if (unlisted_bad > 0) bad << unlisted_bad << " unlisted ghosts changed at refresh_listed\n";
  // Poisoned (tests of the engine): the unlisted copies' moving fields are NaN, the listed kept.
  halo.set_poison_unlisted(true);
  halo.select(comm, p, listed);
  int poison_bad = 0;
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot) {
    const auto k = static_cast<std::size_t>(p.id[g_slot]);
    if (k >= cloud.size()) continue;
    const bool nan = p.x[g_slot].array().isNaN().all() && p.v[g_slot].array().isNaN().all() &&
                     p.omega[g_slot].array().isNaN().all() && p.contacts[g_slot] == -1;
    const bool kept = same_bits(p.x[g_slot], later_x(k)) && same_bits(p.v[g_slot], later_v(k)) &&
                      same_bits(p.omega[g_slot], cloud.w[k]) &&
                      p.contacts[g_slot] == moved_contacts(k) + 1;
    poison_bad += is_listed(p.id[g_slot]) ? !kept : !nan;
  }
  if (poison_bad > 0) bad << poison_bad << " ghosts wrongly poisoned or not\n";
  // A full refresh brings every copy back.
  halo.refresh(comm, p);
  int unpoisoned_bad = 0;
  for (std::size_t g_slot = p.n_owned; g_slot < p.size(); ++g_slot) {
    const auto k = static_cast<std::size_t>(p.id[g_slot]);
    if (k >= cloud.size()) continue;
    unpoisoned_bad += !same_bits(p.x[g_slot], later_x(k)) || !same_bits(p.v[g_slot], later_v(k)) ||
                      !same_bits(p.omega[g_slot], cloud.w[k]) ||
                      p.contacts[g_slot] != moved_contacts(k) + 1;
  }
  if (unpoisoned_bad > 0) bad << unpoisoned_bad << " ghosts still poisoned after a full refresh\n";
  // Any change to the plan ends the selection, and a listed refresh without one is refused
  // (on every rank alike, so no exchange is left half done).
  halo.shift_ghosts(0);
  if (halo.selected()) bad << "shift_ghosts left the selection in place\n";
  bool refused = false;
  try {
    halo.refresh_listed(comm, p);
  } catch (const std::logic_error&) {
    refused = true;
  }
  if (!refused) bad << "refresh_listed ran without a selection\n";
  halo.select(comm, p, listed);
  for (std::size_t i = 0; i < p.n_owned; ++i) // back inside the grid for the rebuild
    p.x[i] = cloud.x[static_cast<std::size_t>(p.id[i])];
  halo.rebuild(comm, dec, p);
  if (halo.selected()) bad << "rebuild left the selection in place\n";
  halo.select(comm, p, std::vector<std::uint8_t>(p.size(), 0));
  if (!halo.neighbor_ranks().empty()) { // (the plan is not used after this)
    halo.add_recv(halo.neighbor_ranks()[0], static_cast<std::int32_t>(p.size()));
    if (halo.selected()) bad << "add_recv left the selection in place\n";
  }
  return bad.str();
}

// Gathers every rank's findings; fails (on every rank, printed by rank 0) if any rank has one.
void expect_no_problems(const Comm& comm, const std::string& what, const std::string& mine) {
  std::vector<char> buf(mine.begin(), mine.end());
  const std::vector<int> lengths = comm.all_gather(static_cast<int>(buf.size()));
  const std::vector<char> all = comm.all_gather_v(buf);
  std::size_t off = 0;
  for (int r = 0; r < comm.size(); ++r) {
    const std::string text(all.begin() + static_cast<long>(off),
                           all.begin() + static_cast<long>(off + lengths[r]));
    off += static_cast<std::size_t>(lengths[r]);
    EXPECT_TRUE(text.empty()) << what << ", rank " << r << " of " << comm.size() << ":\n" << text;
  }
}

struct GridCase {
  const char* name;
  Vec3 lo, hi;
  double min_cell;
};

const GridCase kGrids[] = {
    {"6x5x4", Vec3(0, 0, 0), Vec3(0.06, 0.05, 0.04), 0.01},
    {"2x2x2", Vec3(-1, -1, -1), Vec3(1, 1, 1), 0.7},
    {"1x1x9", Vec3(0, 0, 0), Vec3(0.01, 0.01, 0.09), 0.01},
    {"7x3x1", Vec3(-0.035, 0.2, 5.0), Vec3(0.035, 0.23, 5.01), 0.01},
    {"4x4x4", Vec3(-0.02, -0.02, -0.02), Vec3(0.02, 0.02, 0.02), 0.01},
};

void run_kind(MapKind kind, const char* kind_name) {
  const Comm world(MPI_COMM_WORLD);
  std::uint64_t seed = 1;
  for (const GridCase& gc : kGrids) {
    const CellGrid g(gc.lo, gc.hi, gc.min_cell);
    for (int trial = 0; trial < 4; ++trial, ++seed) {
      const Cloud cloud = make_cloud(g, 600, seed);
      const std::vector<int> owner = make_owner(g, world.size(), kind, seed * 7919);
      const std::string what =
          std::string(kind_name) + " map on grid " + gc.name + ", trial " + std::to_string(trial);
      expect_no_problems(world, what, check_trial(world, g, cloud, owner));
    }
  }
}

} // namespace

TEST(HaloPlan, UniformRandomMap) {
  run_kind(MapKind::Uniform, "uniform random");
}

TEST(HaloPlan, MapLeavingLastRankWithoutCells) {
  run_kind(MapKind::LastRankEmpty, "last-rank-empty");
}

TEST(HaloPlan, AllCellsOnRankZero) {
  run_kind(MapKind::OnlyRankZero, "all-on-rank-0");
}

TEST(HaloPlan, OctantBlocks) {
  run_kind(MapKind::Blocks, "octant blocks");
}

TEST(HaloPlan, DecompositionNeighborRanksMatchBruteForce) {
  const Comm world(MPI_COMM_WORLD);
  const CellGrid g(Vec3(0, 0, 0), Vec3(0.06, 0.05, 0.04), 0.01);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Decomposition dec(g, make_owner(g, world.size(), MapKind::Uniform, seed), world.size());
    for (int r = 0; r < world.size(); ++r) {
      std::set<int> want;
      for (CellIndex i = 0; i < g.n_cells(); ++i)
        for (CellIndex j = 0; j < g.n_cells(); ++j)
          if (dec.owner(i) == r && dec.owner(j) != r && adjacent(g.coords_of(i), g.coords_of(j)))
            want.insert(dec.owner(j));
      EXPECT_EQ(dec.neighbor_ranks(r), std::vector<int>(want.begin(), want.end()))
          << "rank " << r << ", seed " << seed;
    }
  }
}
