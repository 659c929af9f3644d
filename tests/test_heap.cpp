// cli/heap.cpp's operator new, linked here on its own (it is the program's, not the libraries'):
// a size that would wrap when rounded up to whole 2 MiB pages is refused with bad_alloc, never
// a small block (operator new's size can come from an untrusted archive's numbers); a large
// block is all the caller's and, where huge pages are not off, starts a 2 MiB page.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <new>
#include <string>

#include "cli/heap.hpp"

TEST(Heap, LargeBlocksAndSizesThatWouldWrap) {
#if MOCAPZ_SANITIZED
  GTEST_SKIP() << "under the sanitizers operator new is theirs";
#else
  mocapz::cli::back_heap_with_huge_pages();
  const std::size_t two_mib = std::size_t{2} << 20;
  for (const std::size_t less : {std::size_t{0}, std::size_t{1}, std::size_t{1} << 20, two_mib - 1}) {
    volatile std::size_t size = SIZE_MAX - less;  // (volatile: no compile-time size warning)
    EXPECT_THROW(::operator delete(::operator new(size)), std::bad_alloc) << "SIZE_MAX - " << less;
  }
  const std::size_t size = (std::size_t{6} << 20) + 12345;
  auto* block = static_cast<unsigned char*>(::operator new(size));
  std::memset(block, 0xa5, size);
  EXPECT_EQ(block[0], 0xa5);
  EXPECT_EQ(block[size - 1], 0xa5);
  std::string thp;
  std::getline(std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled"), thp);
  if (!thp.empty() && thp.find("[never]") == std::string::npos) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(block) % two_mib, 0u) << "huge pages: " << thp;
  }
  ::operator delete(block);
#endif
}
