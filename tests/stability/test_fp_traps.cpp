// The floating-point traps of the debug build (issue #11): enable_fp_traps() turns a division by
// zero, an invalid operation and an overflow into SIGFPE at the faulting instruction, and leaves
// exact and merely inexact arithmetic alone. Each case runs in a forked child (death test).
#include "segdem/fp_traps.hpp"

#include <cfenv>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <gtest/gtest.h>

namespace {

// volatile: the compiler must not fold the operation at compile time.
volatile double zero = 0.0, one = 1.0, huge = 1e300, minus_one = -1.0;

[[noreturn]] void trapped_then(double (*op)()) {
  if (!segdem::enable_fp_traps()) std::_Exit(2);
  volatile double r = op();
  (void)r;
  std::_Exit(0); // not trapped
}

} // namespace

TEST(FpTraps, DivisionByZeroInvalidAndOverflowRaiseSigfpe) {
  EXPECT_EXIT(trapped_then([] { return one / zero; }), testing::KilledBySignal(SIGFPE), "");
  EXPECT_EXIT(trapped_then([] { return zero / zero; }), testing::KilledBySignal(SIGFPE), "");
  EXPECT_EXIT(trapped_then([] { return std::sqrt(minus_one); }), testing::KilledBySignal(SIGFPE),
              "");
  EXPECT_EXIT(trapped_then([] { return huge * huge; }), testing::KilledBySignal(SIGFPE), "");
}

TEST(FpTraps, OrdinaryArithmeticIsNotTrapped) {
  // 1/3 is inexact and 1e-300 * 1e-300 underflows: neither is trapped.
  EXPECT_EXIT(trapped_then([] { return one / 3.0 + 1e-300 * (1e-300 * one); }),
              testing::ExitedWithCode(0), "");
}
