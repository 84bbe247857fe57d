// Small scenes built in code for tests: the paper's material (Table 2) in a closed box, no
// walls, no gravity, no feed. Tests change what they need.
#pragma once

#include "segdem/scene.hpp"

namespace segdem::scenes {

inline SpeciesSpec paper_species(const char* name, double diameter, double fraction) {
  SpeciesSpec s;
  s.name = name;
  s.diameter = diameter;
  s.density = 900.0;
  s.youngs_modulus = 1.0e7;
  s.poisson_ratio = 0.3;
  s.feed_fraction = fraction;
  return s;
}

// Species 0 = small (2 mm), species 1 = large (5 mm).
inline Scene paper_scene(double dt = 1e-6, double duration = 1e-3) {
  Scene s;
  s.name = "test";
  s.seed = 1;
  s.domain_lo = Vec3(-0.1, -0.1, -0.1);
  s.domain_hi = Vec3(0.1, 0.1, 0.1);
  s.gravity = Vec3::Zero();
  s.species = {paper_species("small", 0.002, 0.5), paper_species("large", 0.005, 0.5)};
  s.time.dt = dt;
  s.time.duration = duration;
  s.neighbor.skin = 0.5e-3;
  s.output.progress_interval = 1e9;
  return s;
}

inline ParticleSpec particle(int species, const Vec3& x, const Vec3& v = Vec3::Zero(),
                             const Vec3& w = Vec3::Zero()) {
  ParticleSpec p;
  p.species = species;
  p.position = x;
  p.velocity = v;
  p.omega = w;
  return p;
}

inline WallSpec floor_wall(double z = 0.0) {
  PlaneWall p;
  p.point = Vec3(0, 0, z);
  p.normal = Vec3::UnitZ();
  return WallSpec{"floor", p};
}

} // namespace segdem::scenes
