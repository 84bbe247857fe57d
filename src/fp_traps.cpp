#include "segdem/fp_traps.hpp"

#include <cfenv>

namespace segdem {

bool enable_fp_traps() {
#if defined(__GLIBC__) && defined(FE_INVALID) && defined(FE_DIVBYZERO) && defined(FE_OVERFLOW)
  std::feclearexcept(FE_ALL_EXCEPT); // a flag raised earlier would trap at the next FP op
  return feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW) != -1;
#else
  return false;
#endif
}

} // namespace segdem
