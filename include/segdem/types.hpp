// Basic numeric types shared by every part of segdem. No logic lives here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry> // cross products
#include <cstdint>

namespace segdem {

using Real = double;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using ParticleId = std::int64_t; // global, unique, never reused
using SpeciesIndex = std::int32_t;

inline constexpr double kPi = 3.14159265358979323846;

} // namespace segdem
