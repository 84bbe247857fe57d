// Floating-point traps for debugging (issue #11): after enable_fp_traps() an invalid operation
// (0/0, inf - inf, sqrt(-1), a comparison with NaN), a division by zero or an overflow raises
// SIGFPE at the instruction that did it, instead of a NaN or inf surfacing steps later. For
// debug and test runs only: code that plants NaN on purpose (input checks, the non-finite
// watchdog) would stop too.
#pragma once

namespace segdem {

// Unmasks FE_INVALID, FE_DIVBYZERO and FE_OVERFLOW for the calling thread; false where the
// platform cannot (then nothing changed).
bool enable_fp_traps();

} // namespace segdem
