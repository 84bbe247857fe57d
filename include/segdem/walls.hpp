// Analytic wall primitives: exact closest point, contact normal and overlap for a sphere.
// Faces are one-sided (the particle side is known), so a fast particle cannot slip through a
// face between two steps; cone and cylinder rims are edges, touched from any side.
#pragma once

#include "segdem/scene.hpp"

#include <optional>
#include <vector>

namespace segdem {

struct WallContact {
  Vec3 n;       // unit normal from the particle centre towards the wall
  double delta; // overlap, > 0
};

// The contact of a sphere (centre x, radius r) with one wall, if they touch.
std::optional<WallContact> wall_contact(const WallShape& wall, const Vec3& x, double r);

// Signed clearance of a point from the wall: distance to the surface, positive on the particle
// side, negative behind a face. Used to place particles (pack, feed) away from walls.
double wall_clearance(const WallShape& wall, const Vec3& x);

} // namespace segdem
