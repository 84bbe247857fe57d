#include "segdem/app/allocator.hpp"

#include <cstdlib> // defines __GLIBC__ when the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace segdem {

void keep_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kLargest = 32 * 1024 * 1024; // glibc's ceiling for M_MMAP_THRESHOLD (64-bit)
  mallopt(M_MMAP_THRESHOLD, kLargest);       // below it, blocks come from the reusable heap
  mallopt(M_TRIM_THRESHOLD, -1);             // never give the heap's top back (mallopt(3))
  mallopt(M_TOP_PAD, kLargest / 4);          // grow the heap in steps, not page by page
#endif
}

} // namespace segdem
