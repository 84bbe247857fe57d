// Cylindrical coordinates of the vessel a scene fills: height along the hopper axis, distance
// from the axis (cone) or from the centre plane (slot), and the wall's distance R(h), so that
// profiles can be binned in r / R(h) like the paper's "radial distance".
#pragma once

#include "segdem/scene.hpp"

#include <string>
#include <vector>

namespace segdem::analyze {

enum class RadialMode { Axisymmetric, Slot };

class HopperGeometry {
public:
  // Axisymmetric when the scene has a cone or cylinder wall (they must share one axis); a slot
  // (plane walls only) otherwise, with the centre plane through the feed inlet (else the domain
  // centre) across the widest horizontal extent of the domain. Throws InputError if the
  // revolved walls do not share an axis.
  static HopperGeometry of(const Scene& scene);

  RadialMode mode() const { return mode_; }
  const char* mode_name() const {
    return mode_ == RadialMode::Axisymmetric ? "axisymmetric" : "slot";
  }
  // Height above the origin (cone: bottom centre of the first revolved wall; slot: z = 0 of
  // the deck on the centre plane), along the axis.
  double height(const Vec3& x) const { return (x - origin_).dot(axis_); }
  // Distance from the axis (axisymmetric) or from the centre plane (slot), >= 0.
  double radial(const Vec3& x) const;
  // Unit vector pointing away from the axis / centre plane at x (for radial velocities).
  Vec3 outward(const Vec3& x) const;
  // Wall distance R(h) > 0: the vessel's radius (half-width) at height h; beyond the walls'
  // height range, the radius at the nearer end.
  double wall_radius(double h) const;
  // R at the height of x on x's own side of the centre plane (slot); wall_radius(h) for a cone.
  double wall_radius_at(const Vec3& x) const;
  // r / R at x, not clamped (a value above 1 is a particle beyond the wall's distance).
  double xi(const Vec3& x) const;
  const Vec3& axis() const { return axis_; }
  std::string describe() const; // one line for summary.json and logs

private:
  struct Segment { // a revolved wall: radius r0 at height h0 to r1 at h1 (axisymmetric mode)
    double h0, h1, r0, r1;
  };
  RadialMode mode_ = RadialMode::Axisymmetric;
  Vec3 origin_ = Vec3::Zero();
  Vec3 axis_ = Vec3::UnitZ();
  Vec3 across_ = Vec3::UnitX(); // slot: normal of the centre plane
  std::vector<Segment> segments_;
  std::vector<PlaneWall> planes_;                            // slot: the side walls
  Vec3 domain_lo_ = Vec3::Zero(), domain_hi_ = Vec3::Zero(); // bounds a side without a wall
  double side_radius(double h, double side) const;           // slot: R on one side (+1 / -1)
};

} // namespace segdem::analyze
