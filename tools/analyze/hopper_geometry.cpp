#include "hopper_geometry.hpp"

#include "frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace segdem::analyze {

namespace {

Vec3 axis_of_gravity(const Scene& s) {
  const double g = s.gravity.norm();
  return g > 0 ? Vec3(-s.gravity / g) : Vec3(Vec3::UnitZ());
}

} // namespace

HopperGeometry HopperGeometry::of(const Scene& scene) {
  HopperGeometry g;
  bool first = true;
  auto add_revolved = [&](const Vec3& bottom, const Vec3& axis, double r0, double r1, double h,
                          const std::string& name) {
    if (first) {
      g.origin_ = bottom;
      g.axis_ = axis.normalized();
      first = false;
    }
    const Vec3 rel = bottom - g.origin_;
    const double along = rel.dot(g.axis_);
    if (std::abs(axis.normalized().dot(g.axis_)) < 1 - 1e-9 ||
        (rel - along * g.axis_).norm() > 1e-9)
      throw InputError("wall '" + name + "' does not share the axis of the first cone or " +
                       "cylinder wall: radial profiles need one vessel axis");
    const double sign = axis.normalized().dot(g.axis_) > 0 ? 1.0 : -1.0;
    const double h0 = along, h1 = along + sign * h;
    g.segments_.push_back(
        {std::min(h0, h1), std::max(h0, h1), h0 <= h1 ? r0 : r1, h0 <= h1 ? r1 : r0});
  };
  for (const WallSpec& w : scene.walls) {
    if (const auto* c = std::get_if<ConeWall>(&w.shape))
      add_revolved(c->bottom_center, c->axis, c->bottom_radius, c->top_radius, c->height, w.name);
    else if (const auto* y = std::get_if<CylinderWall>(&w.shape))
      add_revolved(y->bottom_center, y->axis, y->radius, y->radius, y->height, w.name);
  }
  if (!g.segments_.empty()) {
    g.mode_ = RadialMode::Axisymmetric;
    return g;
  }
  g.mode_ = RadialMode::Slot;
  g.axis_ = axis_of_gravity(scene);
  const Vec3 centre =
      scene.feed.enabled ? scene.feed.center : Vec3(0.5 * (scene.domain_lo + scene.domain_hi));
  // The centre plane is normal to the widest horizontal direction of the domain.
  const Vec3 extent = scene.domain_hi - scene.domain_lo;
  Vec3 best = Vec3::UnitX();
  double widest = -1;
  for (const Vec3& e : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ())}) {
    const Vec3 across = e - e.dot(g.axis_) * g.axis_;
    if (across.norm() < 0.5) continue; // (nearly) along the axis
    const double w = std::abs(extent.dot(e));
    if (w > widest) {
      widest = w;
      best = across.normalized();
    }
  }
  g.across_ = best;
  g.domain_lo_ = scene.domain_lo;
  g.domain_hi_ = scene.domain_hi;
  g.origin_ = centre - centre.dot(g.axis_) * g.axis_; // height 0 at the deck's z = 0
  for (const WallSpec& w : scene.walls)
    if (const auto* p = std::get_if<PlaneWall>(&w.shape)) g.planes_.push_back(*p);
  return g;
}

double HopperGeometry::radial(const Vec3& x) const {
  const Vec3 rel = x - origin_;
  if (mode_ == RadialMode::Slot) return std::abs(rel.dot(across_));
  return (rel - rel.dot(axis_) * axis_).norm();
}

Vec3 HopperGeometry::outward(const Vec3& x) const {
  const Vec3 rel = x - origin_;
  if (mode_ == RadialMode::Slot) return rel.dot(across_) >= 0 ? across_ : Vec3(-across_);
  const Vec3 radial = rel - rel.dot(axis_) * axis_;
  const double n = radial.norm();
  return n > 0 ? Vec3(radial / n) : Vec3::Zero(); // on the axis: no radial direction
}

double HopperGeometry::wall_radius(double h) const {
  if (mode_ == RadialMode::Axisymmetric) {
    double r = std::numeric_limits<double>::infinity();
    double nearest_gap = std::numeric_limits<double>::infinity(), nearest_r = 0;
    for (const Segment& s : segments_) {
      if (h >= s.h0 && h <= s.h1) {
        const double t = s.h1 > s.h0 ? (h - s.h0) / (s.h1 - s.h0) : 0.0;
        r = std::min(r, s.r0 + t * (s.r1 - s.r0));
      } else {
        const double gap = h < s.h0 ? s.h0 - h : h - s.h1;
        if (gap < nearest_gap) {
          nearest_gap = gap;
          nearest_r = h < s.h0 ? s.r0 : s.r1;
        }
      }
    }
    return std::isfinite(r) ? r : nearest_r;
  }
  return 0.5 * (side_radius(h, 1.0) + side_radius(h, -1.0));
}

// Slot: from the centre plane at height h along side * across, the nearest plane whose particle
// side faces the centre, else the domain boundary.
double HopperGeometry::side_radius(double h, double side) const {
  const Vec3 c = origin_ + h * axis_;
  const Vec3 dir = side * across_;
  double t_min = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) { // the domain box
    if (std::abs(dir[k]) < 1e-12) continue;
    const double t = ((dir[k] > 0 ? domain_hi_[k] : domain_lo_[k]) - c[k]) / dir[k];
    if (t > 0) t_min = std::min(t_min, t);
  }
  for (const PlaneWall& p : planes_) {
    const double toward = p.normal.dot(dir);
    if (toward >= -1e-12) continue; // the ray does not run into its back
    const double t = p.normal.dot(p.point - c) / toward;
    if (t > 0) t_min = std::min(t_min, t);
  }
  return std::isfinite(t_min) ? t_min : 0.0;
}

double HopperGeometry::wall_radius_at(const Vec3& x) const {
  const double h = height(x);
  if (mode_ == RadialMode::Axisymmetric) return wall_radius(h);
  return side_radius(h, (x - origin_).dot(across_) >= 0 ? 1.0 : -1.0);
}

double HopperGeometry::xi(const Vec3& x) const {
  const double R = wall_radius_at(x);
  return R > 0 ? radial(x) / R : 0.0;
}

std::string HopperGeometry::describe() const {
  std::ostringstream s;
  s.precision(6);
  if (mode_ == RadialMode::Axisymmetric) {
    s << "axisymmetric: axis (" << axis_.x() << ", " << axis_.y() << ", " << axis_.z()
      << ") through (" << origin_.x() << ", " << origin_.y() << ", " << origin_.z()
      << "); r = distance from the axis, R(h) = radius of the cone/cylinder walls";
  } else {
    s << "slot: centre plane normal (" << across_.x() << ", " << across_.y() << ", " << across_.z()
      << ") through (" << origin_.x() << ", " << origin_.y() << ", " << origin_.z()
      << "); r = distance from the centre plane, R(h) = half-width between the "
      << "side walls";
  }
  return s.str();
}

} // namespace segdem::analyze
