// keep_freed_memory(): a block of the size a rebuild's scratch has comes from the heap (not a
// separate mapping) and stays in the process once freed, so the next rebuild reuses its pages
// instead of faulting fresh zeroed ones in. Without the call glibc maps such a block apart and
// unmaps it on free (this test then fails).
#include "segdem/app/allocator.hpp"

#include <cstdlib> // defines __GLIBC__ when the C library is glibc
#include <gtest/gtest.h>

#if !defined(__GLIBC__)
#error "keep_freed_memory() and this test are written for glibc (Debian's C library)"
#endif
#include <malloc.h>

TEST(Allocator, RebuildSizedBlocksComeFromTheHeapAndStayAfterFree) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer replaces malloc: glibc's thresholds do not apply (the "
                  "Release build of tools/test runs this test)";
#endif
  segdem::keep_freed_memory();
  constexpr std::size_t kBlock = 16u << 20; // the history records of ~200k contacts
  const struct mallinfo2 before = mallinfo2();
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  static_cast<volatile char*>(block)[kBlock - 1] = 1; // touch it
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblkhd, before.hblkhd) << "the block was mapped apart from the heap";
  std::free(block);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.fordblks, kBlock) << "the freed block went back to the kernel";
  EXPECT_GE(after.arena, during.arena) << "the heap shrank on free";
}
