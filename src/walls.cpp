#include "segdem/walls.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace segdem {

namespace {

// A unit vector perpendicular to `axis`, fixed for a given axis: the radial direction used when
// a point lies exactly on the axis.
Vec3 any_perpendicular(const Vec3& axis) {
  const Vec3 trial = std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (trial - trial.dot(axis) * axis).normalized();
}

std::optional<WallContact> plane_contact(const PlaneWall& w, const Vec3& x, double r) {
  const Vec3 rel = x - w.point;
  const double s = rel.dot(w.normal); // signed distance, > 0 on the particle side
  if (s >= r || s <= -r) return std::nullopt;
  const Vec3 in_plane = rel - s * w.normal;
  const double rho = in_plane.norm();
  if (rho >= w.inner_radius && rho <= w.outer_radius) return WallContact{-w.normal, r - s};
  // Beyond an edge of the annulus: the contact is with the rim, the nearest edge circle. On the
  // particle side (s >= 0) it meets the face contact continuously where the centre's projection
  // crosses the edge. Behind the plane the face is one-sided (it pushes the centre back out), so
  // a centre behind the plane crossing the edge sees the contact flip: a thin plate approached
  // from behind is not modelled.
  const double edge = rho < w.inner_radius ? w.inner_radius : w.outer_radius;
  const Vec3 e_r = rho > 0 ? Vec3(in_plane / rho) : any_perpendicular(w.normal);
  const Vec3 d = (w.point + edge * e_r) - x;
  const double dist = d.norm();
  if (dist >= r || dist == 0) return std::nullopt;
  return WallContact{d / dist, r - dist};
}

// A surface of revolution given by one straight meridian segment from (r0, 0) to (r1, h) in
// (radius, height) coordinates around `axis`; particles live on the axis side.
std::optional<WallContact> revolved_segment_contact(const Vec3& origin, const Vec3& axis, double r0,
                                                    double r1, double h, const Vec3& x, double r) {
  const Vec3 rel = x - origin;
  const double z = rel.dot(axis);
  const Vec3 radial = rel - z * axis;
  const double rho = radial.norm();
  const Vec3 e_r = rho > 0 ? Vec3(radial / rho) : any_perpendicular(axis);
  // Meridian segment B -> T; its inward normal points towards the axis.
  const double sx = r1 - r0, sz = h;
  const double len2 = sx * sx + sz * sz;
  const double t = ((rho - r0) * sx + z * sz) / len2;
  if (t > 0 && t < 1) { // the face: one-sided signed distance
    const double len = std::sqrt(len2);
    const double in_r = -sz / len, in_z = sx / len; // inward unit normal in (rho, z)
    const double s = (rho - r0) * in_r + z * in_z;  // > 0 inside
    if (s >= r || s <= -r) return std::nullopt;
    const Vec3 n_in = in_r * e_r + in_z * axis;
    return WallContact{-n_in, r - s};
  }
  // A rim: the circle at the nearer end of the segment.
  const double cr = t <= 0 ? r0 : r1, cz = t <= 0 ? 0.0 : h;
  const Vec3 closest = origin + cz * axis + cr * e_r;
  const Vec3 d = closest - x;
  const double dist = d.norm();
  if (dist >= r || dist == 0) return std::nullopt;
  return WallContact{d / dist, r - dist};
}

double revolved_segment_clearance(const Vec3& origin, const Vec3& axis, double r0, double r1,
                                  double h, const Vec3& x) {
  const Vec3 rel = x - origin;
  const double z = rel.dot(axis);
  const double rho = (rel - z * axis).norm();
  const double sx = r1 - r0, sz = h;
  const double len = std::sqrt(sx * sx + sz * sz);
  const double face = (rho - r0) * (-sz / len) + z * (sx / len);
  if (z < 0 || z > h) { // beyond the ends: distance to the nearer rim, positive if within radius
    const double cr = z < 0 ? r0 : r1, cz = z < 0 ? 0.0 : h;
    const double dist = std::hypot(rho - cr, z - cz);
    return rho <= cr ? std::max(face, dist) : -dist;
  }
  return face;
}

// One overload per wall type: std::visit over them does not compile when a new type of
// WallShape has none (instead of throwing bad_variant_access at run time).
std::optional<WallContact> contact_of(const PlaneWall& p, const Vec3& x, double r) {
  return plane_contact(p, x, r);
}
std::optional<WallContact> contact_of(const ConeWall& c, const Vec3& x, double r) {
  return revolved_segment_contact(c.bottom_center, c.axis, c.bottom_radius, c.top_radius, c.height,
                                  x, r);
}
std::optional<WallContact> contact_of(const CylinderWall& y, const Vec3& x, double r) {
  return revolved_segment_contact(y.bottom_center, y.axis, y.radius, y.radius, y.height, x, r);
}

double clearance_of(const PlaneWall& p, const Vec3& x) {
  return (x - p.point).dot(p.normal);
}
double clearance_of(const ConeWall& c, const Vec3& x) {
  return revolved_segment_clearance(c.bottom_center, c.axis, c.bottom_radius, c.top_radius,
                                    c.height, x);
}
double clearance_of(const CylinderWall& y, const Vec3& x) {
  return revolved_segment_clearance(y.bottom_center, y.axis, y.radius, y.radius, y.height, x);
}

} // namespace

std::optional<WallContact> wall_contact(const WallShape& wall, const Vec3& x, double r) {
  return std::visit([&](const auto& w) { return contact_of(w, x, r); }, wall);
}

double wall_clearance(const WallShape& wall, const Vec3& x) {
  return std::visit([&](const auto& w) { return clearance_of(w, x); }, wall);
}

} // namespace segdem
