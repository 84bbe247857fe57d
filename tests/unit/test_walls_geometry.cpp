// Wall primitives (physics.md 1.6): exact distance, contact normal (from the particle centre
// towards the nearest wall point) and overlap for planes, cones and cylinders at points whose
// answer is known from elementary geometry; rim (edge) contacts; no contact just out of range;
// and a sphere in the cone-floor corner of a hopper touching both walls in a Simulation.
#include "physics_helpers.hpp"
#include "segdem/simulation.hpp"
#include "segdem/walls.hpp"

#include <gtest/gtest.h>

using namespace segdem;

namespace {

constexpr double kR = 1e-3;    // sphere radius used for the pure geometry tests
constexpr double kTol = 1e-12; // geometry is exact up to round-off (lengths ~0.1 m)

void expect_contact(const std::optional<WallContact>& c, const Vec3& n, double delta,
                    const char* what) {
  ASSERT_TRUE(c.has_value()) << what << ": expected a contact";
  EXPECT_NEAR((c->n - n).norm(), 0.0, 1e-9)
      << what << ": normal " << c->n.transpose() << " expected " << n.transpose();
  EXPECT_NEAR(c->delta, delta, kTol) << what << ": overlap";
}

double deg(double d) {
  return d * phys::kPiD / 180.0;
}

// --- plane -------------------------------------------------------------------------------------

TEST(WallGeometry, PlaneDistanceAndNormal) {
  PlaneWall w;
  w.point = Vec3(0.01, -0.02, 0.03);
  w.normal = Vec3(0, std::sin(deg(20)), std::cos(deg(20))); // tilted, unit
  const Vec3 along = Vec3(1, 0, 0);                         // a direction in the plane
  for (double s : {0.2 * kR, 0.5 * kR, 0.999 * kR}) {
    const Vec3 x = w.point + 0.037 * along + s * w.normal;
    expect_contact(wall_contact(w, x, kR), -w.normal, kR - s, "plane face");
    EXPECT_NEAR(wall_clearance(w, x), s, kTol);
  }
  // Exactly touching (zero overlap; an axis-aligned plane so the distance is exact), or just out
  // of range: no contact.
  EXPECT_FALSE(wall_contact(PlaneWall{}, Vec3(0.037, -0.01, kR), kR).has_value());
  EXPECT_FALSE(wall_contact(w, w.point + (kR + 1e-9) * w.normal, kR).has_value());
  // One-sided face: a centre slightly behind the face is pushed back out (overlap > R), a centre
  // more than R behind it is out of contact.
  expect_contact(wall_contact(w, w.point - 0.5 * kR * w.normal, kR), -w.normal, 1.5 * kR,
                 "plane, centre behind the face");
  EXPECT_FALSE(wall_contact(w, w.point - 1.5 * kR * w.normal, kR).has_value());
  EXPECT_NEAR(wall_clearance(w, w.point - 0.5 * kR * w.normal), -0.5 * kR, kTol);
}

TEST(WallGeometry, PlaneAnnulusBounds) {
  PlaneWall w;
  w.normal = Vec3::UnitZ();
  w.inner_radius = 0.01;
  w.outer_radius = 0.05;
  expect_contact(wall_contact(w, Vec3(0.03, 0, 0.5 * kR), kR), -Vec3::UnitZ(), 0.5 * kR,
                 "ring, inside the annulus");
  EXPECT_FALSE(wall_contact(w, Vec3(0.005, 0, 0.5 * kR), kR).has_value()) << "in the hole";
  EXPECT_FALSE(wall_contact(w, Vec3(0, 0.06, 0.5 * kR), kR).has_value()) << "beyond the disc";
  // Past an edge, the contact is with the edge circle: distance and normal to the nearest rim
  // point, and the same contact as the face's where the projection is on the edge.
  const Vec3 in_hole(0.01 - 0.3 * kR, 0, 0.5 * kR);
  const Vec3 to_inner = Vec3(0.01, 0, 0) - in_hole;
  expect_contact(wall_contact(w, in_hole, kR), to_inner.normalized(), kR - to_inner.norm(),
                 "ring, over the hole next to the inner rim");
  const Vec3 outside(0, 0.05 + 0.4 * kR, -0.2 * kR); // below the plane, beside the outer rim
  const Vec3 to_outer = Vec3(0, 0.05, 0) - outside;
  expect_contact(wall_contact(w, outside, kR), to_outer.normalized(), kR - to_outer.norm(),
                 "ring, beside the outer rim");
  expect_contact(wall_contact(w, Vec3(0.05, 0, 0.5 * kR), kR), -Vec3::UnitZ(), 0.5 * kR,
                 "ring, projection on the outer edge");
  expect_contact(wall_contact(w, Vec3(0.05 * (1 + 1e-12), 0, 0.5 * kR), kR), -Vec3::UnitZ(),
                 0.5 * kR, "ring, projection just past the outer edge");
  EXPECT_FALSE(wall_contact(w, Vec3(0.01 - 1.01 * kR, 0, 0), kR).has_value()) << "clear of the rim";
}

// --- cylinder ----------------------------------------------------------------------------------

CylinderWall test_cylinder() {
  CylinderWall c;
  c.bottom_center = Vec3(0.001, -0.002, 0.0);
  c.axis = Vec3::UnitZ();
  c.radius = 0.05;
  c.height = 0.1;
  return c;
}

TEST(WallGeometry, CylinderFaceDistanceAndNormal) {
  const CylinderWall c = test_cylinder();
  for (double az : {0.0, 30.0, 135.0, 250.0}) {
    const Vec3 e_r(std::cos(deg(az)), std::sin(deg(az)), 0);
    for (double gap : {0.1 * kR, 0.7 * kR}) {
      const Vec3 x = c.bottom_center + (c.radius - gap) * e_r + 0.04 * Vec3::UnitZ();
      expect_contact(wall_contact(c, x, kR), e_r, kR - gap, "cylinder face");
      EXPECT_NEAR(wall_clearance(c, x), gap, kTol);
    }
    const Vec3 out = c.bottom_center + (c.radius - kR - 1e-9) * e_r + 0.04 * Vec3::UnitZ();
    EXPECT_FALSE(wall_contact(c, out, kR).has_value()) << "just out of range, az " << az;
  }
  // Far from the wall (on the axis): no contact, clearance = radius.
  EXPECT_FALSE(wall_contact(c, c.bottom_center + 0.05 * Vec3::UnitZ(), kR).has_value());
  EXPECT_NEAR(wall_clearance(c, c.bottom_center + 0.05 * Vec3::UnitZ()), c.radius, kTol);
}

TEST(WallGeometry, CylinderRimContacts) {
  const CylinderWall c = test_cylinder();
  const Vec3 top = c.bottom_center + c.height * Vec3::UnitZ();
  // Above the top rim, inside and outside the radius: the rim circle is the nearest point, at a
  // distance of 0.5 R (a 3-4-5 triangle).
  expect_contact(wall_contact(c, top + Vec3(c.radius - 0.3 * kR, 0, 0.4 * kR), kR),
                 Vec3(0.6, 0, -0.8), 0.5 * kR, "top rim from inside");
  expect_contact(wall_contact(c, top + Vec3(c.radius + 0.3 * kR, 0, 0.4 * kR), kR),
                 Vec3(-0.6, 0, -0.8), 0.5 * kR, "top rim from outside");
  // Below the bottom rim.
  expect_contact(wall_contact(c, c.bottom_center + Vec3(0, c.radius - 0.3 * kR, -0.4 * kR), kR),
                 Vec3(0, 0.6, 0.8), 0.5 * kR, "bottom rim");
  // Just out of reach of the rim.
  const double s = (1.0 + 1e-6) / 0.5; // scales the 3-4-5 offset to a distance of R (1 + 1e-6)
  EXPECT_FALSE(
      wall_contact(c, top + Vec3(c.radius + 0.3 * s * kR, 0, 0.4 * s * kR), kR).has_value());
}

// --- cone --------------------------------------------------------------------------------------

// A hopper: bottom radius 10 mm, face 60 deg from the horizontal, 0.1 m tall.
constexpr double kTheta = 60.0;
ConeWall test_cone() {
  ConeWall c;
  c.bottom_center = Vec3(0, 0, 0.02);
  c.axis = Vec3::UnitZ();
  c.bottom_radius = 0.01;
  c.height = 0.1;
  c.top_radius = 0.01 + 0.1 / std::tan(deg(kTheta));
  return c;
}

// The face at height z has radius r0 + z cot(theta); a point at horizontal gap g inside it is at
// perpendicular distance g sin(theta), and the nearest wall point lies along
// (sin theta e_r, -cos theta) (outwards and down for a hopper).
TEST(WallGeometry, ConeFaceDistanceAndNormal) {
  const ConeWall c = test_cone();
  const double th = deg(kTheta);
  for (double az : {0.0, 45.0, 200.0}) {
    const Vec3 e_r(std::cos(deg(az)), std::sin(deg(az)), 0);
    const Vec3 n = std::sin(th) * e_r - std::cos(th) * Vec3::UnitZ();
    for (double z : {0.01, 0.05, 0.09}) {
      const double rho_face = c.bottom_radius + z / std::tan(th);
      for (double s : {0.2 * kR, 0.9 * kR}) {
        const double g = s / std::sin(th);
        const Vec3 x = c.bottom_center + (rho_face - g) * e_r + z * Vec3::UnitZ();
        expect_contact(wall_contact(c, x, kR), n, kR - s, "cone face");
        EXPECT_NEAR(wall_clearance(c, x), s, 1e-11);
      }
      const double g_out = (kR + 1e-9) / std::sin(th);
      const Vec3 out = c.bottom_center + (rho_face - g_out) * e_r + z * Vec3::UnitZ();
      EXPECT_FALSE(wall_contact(c, out, kR).has_value()) << "just out of range";
    }
  }
  // A 45-degree cone as a second check: gap g horizontal -> distance g / sqrt(2).
  ConeWall c45 = c;
  c45.top_radius = c.bottom_radius + c.height;
  const Vec3 x = c45.bottom_center + Vec3(0.01 + 0.03 - 1e-3, 0, 0.03);
  expect_contact(wall_contact(c45, x, kR), Vec3(1, 0, -1).normalized(), kR - 1e-3 / std::sqrt(2.0),
                 "45-degree cone face");
}

TEST(WallGeometry, ConeRimContacts) {
  const ConeWall c = test_cone();
  const Vec3 b = c.bottom_center;
  // Below the orifice edge (the bottom rim), the rim circle is nearest: 3-4-5 triangle.
  expect_contact(wall_contact(c, b + Vec3(c.bottom_radius - 0.3 * kR, 0, -0.4 * kR), kR),
                 Vec3(0.6, 0, 0.8), 0.5 * kR, "bottom rim from below");
  // In the orifice, level with the rim: the projection on the meridian falls before its start,
  // so the rim is the nearest wall point, at distance sqrt(0.8^2 + 0.1^2) R.
  {
    const Vec3 x = b + Vec3(0, -(c.bottom_radius - 0.8 * kR), 0.1 * kR);
    const double d = std::sqrt(0.64 + 0.01) * kR;
    expect_contact(wall_contact(c, x, kR), Vec3(0, -0.8, -0.1).normalized(), kR - d,
                   "bottom rim in the orifice");
  }
  // Above the top rim, outside it.
  const Vec3 top = b + c.height * Vec3::UnitZ();
  expect_contact(wall_contact(c, top + Vec3(c.top_radius + 0.3 * kR, 0, 0.4 * kR), kR),
                 Vec3(-0.6, 0, -0.8), 0.5 * kR, "top rim from outside");
  // Just out of reach of the bottom rim.
  const double s = (1.0 + 1e-6) / 0.5; // scales the 3-4-5 offset to a distance of R (1 + 1e-6)
  EXPECT_FALSE(
      wall_contact(c, b + Vec3(c.bottom_radius - 0.3 * s * kR, 0, -0.4 * s * kR), kR).has_value());
  // On the axis in the orifice: far from everything.
  EXPECT_FALSE(wall_contact(c, b, kR).has_value());
}

// A sphere resting in the corner between the hopper floor and the cone face touches both: the
// floor below its centre and the face below and outside it (the contact point on the face is at
// height (R - delta)(1 - cos theta) > 0 above the floor, so it is a face contact, not a rim).
TEST(WallGeometry, ConePlaneCornerGetsBothContacts) {
  const ConeWall c = test_cone();
  const double th = deg(kTheta), r = phys::radius(0);
  const double d_floor = 2e-6, d_face = 3e-6; // small overlaps
  PlaneWall floor;
  floor.point = c.bottom_center;
  floor.normal = Vec3::UnitZ();
  const double z = r - d_floor;
  const double rho = c.bottom_radius + z / std::tan(th) - (r - d_face) / std::sin(th);
  const Vec3 x = c.bottom_center + Vec3(rho, 0, z);
  const Vec3 n_face(std::sin(th), 0, -std::cos(th));
  expect_contact(wall_contact(floor, x, r), -Vec3::UnitZ(), d_floor, "corner: floor");
  ASSERT_TRUE(wall_contact(c, x, r).has_value()) << "corner: cone face";
  EXPECT_NEAR(wall_contact(c, x, r)->delta, d_face, 1e-12);
  EXPECT_NEAR((wall_contact(c, x, r)->n - n_face).norm(), 0.0, 1e-9);

  // In a Simulation: both contacts are found and the force of the initial state (the one the
  // first half-kick uses) is the sum of the two Hertz forces (sphere at rest, no gravity: no
  // damping, no friction). After a step the sphere has moved and the overlaps changed.
  Scene s = phys::box_scene(1e-6, Vec3(-0.1, -0.1, -0.01), Vec3(0.1, 0.1, 0.15));
  s.walls = {WallSpec{"cone", c}, WallSpec{"floor", floor}};
  s.particles = {scenes::particle(0, x)};
  Simulation sim(s, Comm());
  sim.prime_forces();
  const Particles& p = sim.particles();
  EXPECT_EQ(p.contacts[0], 2);
  const Vec3 expect =
      phys::hertz_force(r, d_floor) * Vec3::UnitZ() - phys::hertz_force(r, d_face) * n_face;
  EXPECT_NEAR((p.f[0] - expect).norm(), 0.0, 1e-9 * expect.norm())
      << p.f[0].transpose() << " vs " << expect.transpose();
}

// A sphere just out of contact range of every wall gets no contact in a Simulation.
TEST(WallGeometry, JustOutOfRangeGetsNoContact) {
  const ConeWall c = test_cone();
  const double th = deg(kTheta), r = phys::radius(0);
  PlaneWall floor;
  floor.point = c.bottom_center;
  floor.normal = Vec3::UnitZ();
  const double z = r + 1e-9;
  const double rho = c.bottom_radius + z / std::tan(th) - (r + 1e-9) / std::sin(th);
  Scene s = phys::box_scene(1e-6, Vec3(-0.1, -0.1, -0.01), Vec3(0.1, 0.1, 0.15));
  s.walls = {WallSpec{"cone", c}, WallSpec{"floor", floor}};
  s.particles = {scenes::particle(0, c.bottom_center + Vec3(rho, 0, z))};
  Simulation sim(s, Comm());
  sim.step();
  EXPECT_EQ(sim.particles().contacts[0], 0);
  EXPECT_EQ(sim.particles().f[0].norm(), 0.0);
}

} // namespace
