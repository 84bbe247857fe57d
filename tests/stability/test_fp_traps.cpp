// The floating-point traps of the debug build (issue #11): enable_fp_traps() turns a division by
// zero, an invalid operation and an overflow into SIGFPE at the faulting instruction, and leaves
// exact and merely inexact arithmetic alone. Each case runs in a forked child (death test).
#include "segdem/fp_traps.hpp"

#include <cfenv>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <gtest/gtest.h>
#include <sys/wait.h>

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderAsan = true;
#else
constexpr bool kUnderAsan = false;
#endif

// volatile: the compiler must not fold the operation at compile time.
volatile double zero = 0.0, one = 1.0, huge = 1e300, minus_one = -1.0;

[[noreturn]] void trapped_then(double (*op)()) {
  if (!segdem::enable_fp_traps()) std::_Exit(2);
  volatile double r = op();
  (void)r;
  std::_Exit(0); // not trapped
}

// Died of SIGFPE: killed by the signal, or, under AddressSanitizer (whose SIGFPE handler reports
// "FPE" and exits with status 1), that report.
constexpr const char* kFpeReport = kUnderAsan ? "AddressSanitizer: FPE" : "";
bool died_of_fpe(int status) {
  return (WIFSIGNALED(status) && WTERMSIG(status) == SIGFPE) ||
         (WIFEXITED(status) && WEXITSTATUS(status) == 1 && kUnderAsan);
}

} // namespace

TEST(FpTraps, DivisionByZeroInvalidAndOverflowRaiseSigfpe) {
  EXPECT_EXIT(trapped_then([] { return one / zero; }), died_of_fpe, kFpeReport);
  EXPECT_EXIT(trapped_then([] { return zero / zero; }), died_of_fpe, kFpeReport);
  EXPECT_EXIT(trapped_then([] { return std::sqrt(minus_one); }), died_of_fpe, kFpeReport);
  EXPECT_EXIT(trapped_then([] { return huge * huge; }), died_of_fpe, kFpeReport);
}

TEST(FpTraps, OrdinaryArithmeticIsNotTrapped) {
  // 1/3 is inexact and 1e-300 * 1e-300 underflows: neither is trapped.
  EXPECT_EXIT(trapped_then([] { return one / 3.0 + 1e-300 * (1e-300 * one); }),
              testing::ExitedWithCode(0), "");
}
