// segdem-analyze's library on constructed inputs with answers known by construction: lattice
// coordination numbers, a fully segregated packing, a known c(r), a known trajectory, the vessel
// radius R(h), and particles without contacts or in empty bins (no NaN, counted as excluded).
#include "analysis.hpp"
#include "contacts.hpp"
#include "hopper_geometry.hpp"
#include "mixing.hpp"
#include "test_scenes.hpp"
#include "trajectories.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <sstream>

using namespace segdem;
using namespace segdem::analyze;

namespace {

constexpr double kSmallD = 0.002, kLargeD = 0.005;

// A cone hopper (bottom radius 5 mm, top 45 mm over 40 mm) over an outlet plate.
Scene cone_scene(double chi) {
  Scene s;
  s.domain_lo = Vec3(-0.05, -0.05, -0.005);
  s.domain_hi = Vec3(0.05, 0.05, 0.1);
  s.gravity = Vec3(0, 0, -9.81);
  s.species = {scenes::paper_species("small", kSmallD, chi),
               scenes::paper_species("large", kLargeD, 1 - chi)};
  ConeWall c;
  c.bottom_radius = 0.005;
  c.top_radius = 0.045;
  c.height = 0.04;
  s.walls.push_back({"cone", c});
  return s;
}

// A box scene without walls (the contact tests add their own).
Scene box_scene(double chi) {
  Scene s = cone_scene(chi);
  s.walls.clear();
  return s;
}

Frame empty_frame(const Scene& s) {
  Frame f;
  f.source = "constructed";
  f.label = "test";
  for (const SpeciesSpec& sp : s.species) f.species_names.push_back(sp.name);
  return f;
}

void add(Frame& f, int species, double radius, const Vec3& x, const Vec3& v = Vec3::Zero()) {
  f.id.push_back(static_cast<ParticleId>(f.id.size()));
  f.species.push_back(species);
  f.radius.push_back(radius);
  f.x.push_back(x);
  f.v.push_back(v);
  f.coordination.push_back(0);
}

// Rows of one table of a frame result, split into fields.
std::vector<std::vector<std::string>> table(const FrameResult& r, const std::string& name) {
  std::vector<std::vector<std::string>> out;
  std::istringstream lines(r.rows.at(name));
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields;
    std::istringstream in(line);
    for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    out.push_back(fields);
  }
  return out;
}

double sphere(double d) {
  return std::numbers::pi / 6 * d * d * d;
}

// A simple cubic lattice of n^3 touching spheres (spacing a hair below the diameter).
Frame cubic_lattice(const Scene& s, int n, int species_index, double d, const Vec3& corner) {
  Frame f = empty_frame(s);
  const double a = d * (1 - 1e-9);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) add(f, species_index, d / 2, corner + a * Vec3(i, j, k));
  return f;
}

} // namespace

TEST(AnalyzeContacts, SimpleCubicLatticeHasItsNeighbourCounts) {
  const Scene s = box_scene(0.5);
  const int n = 5;
  const Frame f = cubic_lattice(s, n, 0, kSmallD, Vec3::Zero());
  const ContactGraph g = find_contacts(f, {}, 0.0);
  std::size_t row = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k, ++row) {
        int expected = 0;
        for (int c : {i, j, k}) expected += (c > 0) + (c < n - 1);
        EXPECT_EQ(g.particle_cn(row), expected) << i << "," << j << "," << k;
      }
  // 3 n^2 (n - 1) bonds in a simple cubic n^3 block.
  EXPECT_EQ(g.pairs(), 3 * n * n * (n - 1));
}

TEST(AnalyzeContacts, FaceCentredCubicInteriorHasTwelve) {
  const Scene s = box_scene(0.5);
  Frame f = empty_frame(s);
  const double d = kSmallD, a = d * std::sqrt(2.0) * (1 - 1e-9); // nearest distance a/sqrt2 < d
  const int n = 4;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const Vec3& b :
             {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)})
          add(f, 0, d / 2, a * (Vec3(i, j, k) + b));
  const ContactGraph g = find_contacts(f, {}, 0.0);
  int interior = 0;
  for (std::size_t p = 0; p < f.size(); ++p) {
    const Vec3 q = f.x[p] / a;
    if (q.minCoeff() >= 1 && q.maxCoeff() <= n - 2) {
      EXPECT_EQ(g.particle_cn(p), 12);
      ++interior;
    }
  }
  EXPECT_GT(interior, 10);
}

TEST(AnalyzeContacts, WallContactsAreCountedApart) {
  Scene s = box_scene(0.5);
  PlaneWall floor; // the bottom layer of the lattice overlaps it by 1 % of a radius
  floor.point = Vec3(0, 0, -0.99 * kSmallD / 2);
  s.walls.push_back({"floor", floor});
  const int n = 3;
  const Frame f = cubic_lattice(s, n, 0, kSmallD, Vec3::Zero());
  const ContactGraph g = find_contacts(f, s.walls, 0.0);
  for (std::size_t p = 0; p < f.size(); ++p) EXPECT_EQ(g.walls[p], f.x[p].z() < 1e-12 ? 1 : 0);
}

TEST(AnalyzeGeometry, ConeRadiusFollowsTheWall) {
  const HopperGeometry g = HopperGeometry::of(cone_scene(0.5));
  EXPECT_EQ(g.mode(), RadialMode::Axisymmetric);
  EXPECT_NEAR(g.wall_radius(0.0), 0.005, 1e-15);
  EXPECT_NEAR(g.wall_radius(0.02), 0.025, 1e-15);
  EXPECT_NEAR(g.wall_radius(0.04), 0.045, 1e-15);
  EXPECT_NEAR(g.wall_radius(0.07), 0.045, 1e-15); // above the cone: its top radius
  EXPECT_NEAR(g.radial(Vec3(0.003, 0.004, 0.01)), 0.005, 1e-15);
  EXPECT_NEAR(g.height(Vec3(0.003, 0.004, 0.01)), 0.01, 1e-15);
}

TEST(AnalyzeGeometry, SlotHalfWidthBetweenInclinedWalls) {
  Scene s = box_scene(0.5);
  s.domain_lo = Vec3(-0.105, -0.0105, -0.005);
  s.domain_hi = Vec3(0.105, 0.0105, 0.5);
  const double c = std::cos(std::numbers::pi / 6), sn = std::sin(std::numbers::pi / 6);
  PlaneWall left, right, side_l, side_r;
  left.point = Vec3(-0.005, 0, 0);
  left.normal = Vec3(c, 0, sn);
  right.point = Vec3(0.005, 0, 0);
  right.normal = Vec3(-c, 0, sn);
  side_l.point = Vec3(-0.1, 0, 0);
  side_l.normal = Vec3(1, 0, 0);
  side_r.point = Vec3(0.1, 0, 0);
  side_r.normal = Vec3(-1, 0, 0);
  s.walls = {{"l", left}, {"r", right}, {"sl", side_l}, {"sr", side_r}};
  const HopperGeometry g = HopperGeometry::of(s);
  EXPECT_EQ(g.mode(), RadialMode::Slot);
  // The V walls are 60 degrees from horizontal: half-width 5 mm + h tan 30 degrees, up to 0.1 m.
  for (double h : {0.0, 0.05, 0.1})
    EXPECT_NEAR(g.wall_radius(h), 0.005 + h * std::tan(std::numbers::pi / 6), 1e-12) << h;
  EXPECT_NEAR(g.wall_radius(0.3), 0.1, 1e-12);
  EXPECT_NEAR(g.radial(Vec3(-0.03, 0.004, 0.2)), 0.03, 1e-15);
}

TEST(AnalyzeMixing, FullySegregatedPackingScoresZero) {
  // Two touching lattices far apart: small particles only touch small ones, large only large.
  // With chi equal to their volume fraction, every sample is pure: S^2 = P(1 - P), index 0.
  const int ns = 6, nl = 3;
  const double vs = ns * ns * ns * sphere(kSmallD), vl = nl * nl * nl * sphere(kLargeD);
  const double chi = vs / (vs + vl);
  const Scene s = box_scene(chi);
  Frame f = cubic_lattice(s, ns, 0, kSmallD, Vec3(-0.006, -0.006, 0));
  const Frame large = cubic_lattice(s, nl, 1, kLargeD, Vec3(0.03, 0.03, 0));
  for (std::size_t p = 0; p < large.size(); ++p) add(f, 1, large.radius[p], large.x[p]);
  AnalysisContext ctx = make_context(s, {});
  ASSERT_TRUE(ctx.mixture);
  const FrameResult r = analyse_frame(f, ctx);
  EXPECT_NEAR(r.bed.mixing.psmi_poole, 0.0, 1e-12);
  EXPECT_NEAR(r.bed.mixing.unlike, 0.0, 0.0);
  EXPECT_EQ(r.bed.n_sampled, static_cast<std::int64_t>(f.size()));
  // Against any measured reference the index is 0 too.
  ctx.reference.measured = true;
  ctx.reference.s2 = 0.1;
  ctx.reference.unlike = 0.2;
  EXPECT_NEAR(analyse_frame(f, ctx).bed.mixing.psmi, 0.0, 1e-12);
}

TEST(AnalyzeMixing, SampleConcentrationsAreVolumeFractions) {
  // One large particle touched by two small ones: its sample is (2 w_S) / (2 w_S + w_L).
  const Scene s = box_scene(0.5);
  Frame f = empty_frame(s);
  add(f, 1, kLargeD / 2, Vec3::Zero());
  const double touch = 0.999 * (kLargeD + kSmallD) / 2;
  add(f, 0, kSmallD / 2, Vec3(touch, 0, 0));
  add(f, 0, kSmallD / 2, Vec3(-touch, 0, 0));
  const AnalysisContext ctx = make_context(s, {});
  const ContactGraph g = find_contacts(f, {}, 0.0);
  const ParticleSamples smp = particle_samples(f, g, *ctx.mixture);
  const double ws = sphere(kSmallD), wl = sphere(kLargeD);
  EXPECT_NEAR(smp.c[0], 2 * ws / (2 * ws + wl), 1e-14);
  EXPECT_NEAR(smp.c[1], ws / (ws + wl), 1e-14);
  EXPECT_DOUBLE_EQ(smp.unlike[0], 1.0);
  EXPECT_DOUBLE_EQ(smp.unlike[1], 1.0);
}

TEST(AnalyzeProfiles, KnownConcentrationPerAnnulus) {
  // Resting, separated particles: 4 small at r/R = 0.1, 3 large and 6 small at r/R = 0.9, all
  // at one height. c(annulus 0) = 1, c(annulus 4) = 6 w_S / (6 w_S + 3 w_L).
  const Scene s = cone_scene(0.5);
  const HopperGeometry geo = HopperGeometry::of(s);
  Frame f = empty_frame(s);
  const double h = 0.03, R = geo.wall_radius(h);
  for (int k = 0; k < 4; ++k) {
    const double phi = 2 * std::numbers::pi * k / 4;
    add(f, 0, kSmallD / 2, Vec3(0.1 * R * std::cos(phi), 0.1 * R * std::sin(phi), h));
  }
  for (int k = 0; k < 9; ++k) {
    const double phi = 2 * std::numbers::pi * k / 9;
    add(f, k % 3 == 0 ? 1 : 0, k % 3 == 0 ? kLargeD / 2 : kSmallD / 2,
        Vec3(0.9 * R * std::cos(phi), 0.9 * R * std::sin(phi), h));
  }
  const FrameResult r = analyse_frame(f, make_context(s, {}));
  const double ws = sphere(kSmallD), wl = sphere(kLargeD);
  int seen = 0;
  for (const auto& row : table(r, "concentration")) {
    if (row[3] != "all") continue;
    const int annulus = std::stoi(row[6]);
    if (annulus == 0) {
      EXPECT_EQ(row[9], "4");
      EXPECT_DOUBLE_EQ(std::stod(row[11]), 1.0);
      ++seen;
    } else if (annulus == 4) {
      EXPECT_EQ(row[9], "6");
      EXPECT_EQ(row[10], "3");
      EXPECT_NEAR(std::stod(row[11]), 6 * ws / (6 * ws + 3 * wl), 1e-9);
      EXPECT_NEAR(std::stod(row[12]), 2 * 6 * ws / (6 * ws + 3 * wl), 1e-9);
      ++seen;
    } else {
      EXPECT_EQ(row[11], "") << "an empty annulus has no concentration";
    }
  }
  EXPECT_EQ(seen, 2);
  // No particle touches another: none is sampled, and all are counted as excluded.
  EXPECT_EQ(r.bed.n_sampled, 0);
  EXPECT_EQ(r.bed.n_no_contact, 13);
}

TEST(AnalyzeProfiles, NoNaNWithExcludedParticlesAndEmptyBins) {
  const Scene s = cone_scene(0.5);
  Frame f = empty_frame(s);
  add(f, 0, kSmallD / 2, Vec3(0, 0, 0.02));                      // resting, no contact
  add(f, 1, kLargeD / 2, Vec3(0.01, 0, 0.05), Vec3(0, 0, -1.5)); // falling
  add(f, 0, kSmallD / 2, Vec3(-0.01, 0, 0.06), Vec3(0.3, 0, 0)); // moving
  const FrameResult r = analyse_frame(f, make_context(s, {}));
  EXPECT_EQ(r.bed.n_moving, 2);
  EXPECT_EQ(r.bed.n_no_contact, 1);
  EXPECT_EQ(r.bed.n_sampled, 0);
  for (const auto& [name, rows] : r.rows) {
    EXPECT_EQ(rows.find("nan"), std::string::npos) << name;
    EXPECT_EQ(rows.find("inf"), std::string::npos) << name;
  }
  // An empty frame too.
  const FrameResult empty = analyse_frame(empty_frame(s), make_context(s, {}));
  for (const auto& [name, rows] : empty.rows) EXPECT_EQ(rows.find("nan"), std::string::npos);
}

TEST(AnalyzeMixing, SegregationSpreadIsZeroForUniformAndOneForPureAnnuli) {
  EXPECT_NEAR(segregation_spread({1, 2, 3}, {1, 2, 3}), 0.0, 1e-15);
  EXPECT_NEAR(segregation_spread({2, 0, 0}, {0, 3, 5}), 1.0, 1e-15);
  EXPECT_TRUE(std::isnan(segregation_spread({0, 0}, {0, 0})));
  EXPECT_TRUE(std::isnan(segregation_spread({1, 2}, {0, 0}))); // one species: undefined
}

TEST(AnalyzeTrajectories, KnownPathStopTimeAndFinalRadius) {
  // A particle drops 30 mm in three frames, slides 4 mm outwards, then rests for two frames.
  const Scene s = cone_scene(0.5);
  const AnalysisContext ctx = make_context(s, {});
  const std::vector<Vec3> path{{0, 0, 0.06},     {0, 0, 0.05},     {0, 0, 0.04},    {0, 0, 0.03},
                               {0.004, 0, 0.03}, {0.004, 0, 0.03}, {0.004, 0, 0.03}};
  const std::vector<double> speed{1.0, 1.2, 1.4, 0.5, 0.01, 0.0, 0.0};
  std::vector<TrackPoint> points;
  for (std::size_t t = 0; t < path.size(); ++t) {
    Frame f = empty_frame(s);
    f.time = 0.01 * static_cast<double>(t);
    add(f, 0, kSmallD / 2, Vec3(0.02, 0.02, 0.01)); // id 0, not tracked
    add(f, 1, kLargeD / 2, path[t], Vec3(speed[t], 0, 0));
    const auto p = track_points(f, static_cast<int>(t), {1}, ctx);
    points.insert(points.end(), p.begin(), p.end());
  }
  std::string rows = trajectory_summary_rows(points, {"small", "large"}, 0.05);
  std::istringstream in(rows);
  std::vector<std::string> f;
  for (std::string x; std::getline(in, x, ',');) f.push_back(x);
  ASSERT_EQ(f.size(), 9u) << rows;
  EXPECT_EQ(f[0], "1");
  EXPECT_EQ(f[1], "large");
  EXPECT_DOUBLE_EQ(std::stod(f[2]), 0.0);
  EXPECT_DOUBLE_EQ(std::stod(f[3]), 0.04); // from frame 4 on it stays below 0.05 m/s
  EXPECT_NEAR(std::stod(f[5]), 0.03 + 0.004, 1e-12);
  EXPECT_NEAR(std::stod(f[6]), 0.03, 1e-12);
  EXPECT_NEAR(std::stod(f[7]), 0.004, 1e-12);
  EXPECT_NEAR(std::stod(f[8]), 0.004 / ctx.geometry.wall_radius(0.03), 1e-9); // 10 digits
}

TEST(AnalyzeTrajectories, SampleIsReproducibleAndPerSpecies) {
  const Scene s = box_scene(0.5);
  Frame f = empty_frame(s);
  for (int k = 0; k < 50; ++k) add(f, k % 5 == 0 ? 1 : 0, kSmallD / 2, Vec3(0.003 * k, 0, 0));
  const auto a = select_tracked(f, {}, 4, 11), b = select_tracked(f, {}, 4, 11);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 8u);
  int large = 0;
  for (ParticleId id : a) large += f.species[static_cast<std::size_t>(id)] == 1;
  EXPECT_EQ(large, 4);
  EXPECT_NE(select_tracked(f, {}, 4, 12), a);
  EXPECT_THROW(select_tracked(f, {999}, 0, 1), InputError);
}

TEST(AnalyzeMixing, OneSpeciesHasNoMixingTablesAndSaysWhy) {
  Scene s = box_scene(1.0);
  s.species.resize(1);
  const AnalysisContext ctx = make_context(s, {});
  EXPECT_FALSE(ctx.mixture);
  EXPECT_NE(ctx.mixture_why.find("1 species"), std::string::npos) << ctx.mixture_why;
  const FrameResult r = analyse_frame(cubic_lattice(s, 3, 0, kSmallD, Vec3::Zero()), ctx);
  EXPECT_EQ(r.rows.count("mixing_bed"), 0u);
  EXPECT_EQ(r.rows.count("coordination"), 1u);
}

TEST(AnalyzeMixing, PooleIndexIsEmptyWhereItsFormFails) {
  // chi = 0.75 with samples of about one small particle: Poole's variance exceeds P(1 - P).
  const Scene s = box_scene(0.75);
  const AnalysisContext ctx = make_context(s, {});
  MixingSums sums;
  const double ws = sphere(kSmallD);
  sums.add(1.0, ws, 2 * ws, 0.0, 0.75);
  sums.add(0.5, ws, 2 * ws, 1.0, 0.75);
  ASSERT_GT(poole_variance(*ctx.mixture, 2 * ws), 0.75 * 0.25);
  EXPECT_TRUE(std::isnan(mixing_values(sums, *ctx.mixture, ctx.reference).psmi_poole));
}

TEST(AnalyzeTables, EveryRowIsAsWideAsItsHeader) {
  // A frame that fills every table: a touching mixture at rest, and one falling particle.
  const Scene s = cone_scene(0.5);
  Frame f = cubic_lattice(s, 4, 0, kSmallD, Vec3(-0.003, -0.003, 0.01));
  add(f, 1, kLargeD / 2, Vec3(0, 0, 0.01 - 0.999 * (kLargeD + kSmallD) / 2));
  add(f, 1, kLargeD / 2, Vec3(0.01, 0, 0.05), Vec3(0, 0, -1));
  const FrameResult r = analyse_frame(f, make_context(s, {}));
  for (const TableInfo& t : frame_tables()) {
    const std::string header = t.header;
    const auto width = std::count(header.begin(), header.end(), ',');
    ASSERT_TRUE(r.rows.count(t.name)) << t.name;
    std::istringstream lines(r.rows.at(t.name));
    int n = 0;
    for (std::string line; std::getline(lines, line); ++n)
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), width) << t.name << ": " << line;
    EXPECT_GT(n, 0) << t.name;
  }
}
