// The 4-wide lane type of the SIMD pair pass: std::experimental::simd (GCC 12's Parallelism TS
// v2, the road to C++26 std::simd) with four doubles, one AVX2 register (the native ABI of an
// AVX2 build: the fixed_size ABI keeps its lanes in an array and is several times slower). Chosen
// over xsimd and Eigen packets because it needs no extra package, its masks make the branch-free
// law read like the scalar one, and the same kernel text compiles for both. Included only by the
// translation unit compiled with -mavx2, so no AVX2 instruction can leak into the rest of the
// binary.
#pragma once

#include "segdem/contact/lanes.hpp"

#include <cmath>
#include <experimental/simd>

namespace segdem {

namespace stdx = std::experimental;
using Pack4 = stdx::native_simd<double>;
using Mask4 = stdx::native_simd_mask<double>;
static_assert(Pack4::size() == 4, "the SIMD pair pass is compiled for AVX2 (4 doubles)");

template <>
struct LaneOps<Pack4> {
  using Mask = Mask4;
  SEGDEM_LANE_INLINE static Pack4 select(const Mask4& m, const Pack4& a, const Pack4& b) {
    Pack4 r = b;
    stdx::where(m, r) = a;
    return r;
  }
  static constexpr int kWidth = 4;
  SEGDEM_LANE_INLINE static Pack4 sqrt(const Pack4& a) { return stdx::sqrt(a); }
  // Lane by lane through std::cbrt, so it is the scalar function's result to the bit.
  SEGDEM_LANE_INLINE static Pack4 cbrt(const Pack4& a) {
    return Pack4([&](auto lane) { return std::cbrt(static_cast<double>(a[lane])); });
  }
  template <class F>
  SEGDEM_LANE_INLINE static Pack4 gather(F&& f) {
    return Pack4([&](auto lane) { return f(static_cast<int>(lane)); });
  }
  template <class F>
  SEGDEM_LANE_INLINE static void scatter(const Pack4& v, F&& f) {
    for (int l = 0; l < 4; ++l) f(l, v[l]);
  }
  static double max_lane(const Pack4& v) { return stdx::hmax(v); }
};

} // namespace segdem
