// The arithmetic the contact law is written in. Every kernel is a template on its lane type T:
// `double` for one contact at a time (walls, tests, the scalar pair pass) or a 4-wide SIMD pack
// (contact/lanes_simd.hpp, the AVX2 pair pass). The same template text gives the same IEEE
// operations in the same order for both, and -ffp-contract=off forbids fusing them, so the
// scalar and SIMD passes agree to the bit. Branches become selects: both sides are computed and
// a mask picks one, so a lane never depends on its neighbours. No MPI, no Eigen.
#pragma once

#include <cmath>

// Kernels are small functions on small structs: they must be inlined into the pair loop.
#define SEGDEM_LANE_INLINE inline __attribute__((always_inline))

namespace segdem {

template <class T>
struct Vec3T {
  T x, y, z;
};

// What a lane type must provide: its mask type, a select, a square and a cube root. Specialised
// here for double and in lanes_simd.hpp for the 4-wide pack (found at instantiation, unlike
// overloads).
template <class T>
struct LaneOps;

template <>
struct LaneOps<double> {
  using Mask = bool;
  static constexpr int kWidth = 1;
  static double select(bool m, double a, double b) { return m ? a : b; }
  static double sqrt(double a) { return std::sqrt(a); }
  static double cbrt(double a) { return std::cbrt(a); }
  // A lane value from f(lane), and the lanes of v handed to f(lane, value).
  template <class F>
  static double gather(F&& f) {
    return f(0);
  }
  template <class F>
  static void scatter(double v, F&& f) {
    f(0, v);
  }
  static double max_lane(double v) { return v; }
};

template <class T, class M>
SEGDEM_LANE_INLINE T select(const M& m, const T& a, const T& b) {
  return LaneOps<T>::select(m, a, b);
}
template <class T>
SEGDEM_LANE_INLINE T lane_sqrt(const T& a) {
  return LaneOps<T>::sqrt(a);
}
template <class T>
T lane_cbrt(const T& a) {
  return LaneOps<T>::cbrt(a);
}

template <class T>
SEGDEM_LANE_INLINE Vec3T<T> operator+(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
SEGDEM_LANE_INLINE Vec3T<T> operator-(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
SEGDEM_LANE_INLINE Vec3T<T> operator*(const T& s, const Vec3T<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
SEGDEM_LANE_INLINE Vec3T<T> operator/(const Vec3T<T>& a, const T& s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <class T>
SEGDEM_LANE_INLINE T dot(const Vec3T<T>& a, const Vec3T<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z; // left to right, as written
}
template <class T>
SEGDEM_LANE_INLINE Vec3T<T> cross(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T, class M>
SEGDEM_LANE_INLINE Vec3T<T> select(const M& m, const Vec3T<T>& a, const Vec3T<T>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
// min(a, b) with std::min's rule (a unless b < a), spelled as a select so both lane types agree.
template <class T>
SEGDEM_LANE_INLINE T lane_min(const T& a, const T& b) {
  return select(b < a, b, a);
}
template <class T>
SEGDEM_LANE_INLINE T lane_max(const T& a, const T& b) {
  return select(a < b, b, a);
}

} // namespace segdem
