// Why: on the virtual machines mocapz is measured on, a first touch of a 4 KiB page costs
// ≈ 12 µs (a trap into the hypervisor), so a one-motion `extract` spent about half of its
// time in ≈ 2,000 page faults (docs/PIPELINE.md, "Process start"). A heap backed by
// transparent huge pages takes one fault per 2 MiB instead. glibc can do this itself
// (GLIBC_TUNABLES=glibc.malloc.hugetlb=1), but only when told before the process starts, so
// the same is done here by hand: the main heap grown once by kHeapReserve and advised as
// huge-page memory, blocks below kMmapThreshold from it instead of a fresh mmap each; larger
// blocks are mappings of their own, advised the same way (operator new, at the end).
// Memory beyond what the program touches is reserved address space, not used memory.
#include "heap.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <thread>

namespace mocapz::cli {
namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
constexpr int kHeapReserve = 64 << 20;       // bytes the heap grows by, up front
constexpr int kMmapThreshold = 4 << 20;      // blocks below this come from the heap, larger ones are mapped
constexpr int kTrimThreshold = 128 << 20;    // free space kept at the top before returning it

void* volatile below_huge_pages = nullptr;  // see the end of back_heap_with_huge_pages (volatile: see `grow`)

// Blocks of kMmapThreshold or more (compress's clip matrices and D × D covariances, tens of
// MB, made in worker threads whose arenas have 4 KiB pages) are mappings of their own, given
// back when freed; operator new below advises them as huge pages before they are touched.
// (Made from an arena and advised there, the freed ones stayed resident: the ×5 database's
// compress peaked 36 MB higher.)
bool large_blocks_in_huge_pages = false;  // set in main() before any thread starts

}  // namespace

void back_heap_with_huge_pages() {
  // Under ASan/TSan malloc is the sanitizer's: mallopt fails and nothing changes. One arena
  // per hardware thread: with one for all, the encoder's threads queued on its lock (the
  // fix-up search allocates per frame) and compress of the shared data took 3.9 s instead of
  // 1.3 in its encode stage without components (docs/PIPELINE.md). The main thread's arena
  // is the advised one; a worker's gets 4 KiB pages.
  const int arenas = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (mallopt(M_ARENA_MAX, arenas) == 0) return;
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
  mallopt(M_TOP_PAD, kHeapReserve);
  // More than the free top of the heap, so the heap grows by the pad. (volatile: a malloc
  // whose result is only freed may be removed by the compiler.)
  void* volatile grow = std::malloc(kHugePage);
  const auto start = reinterpret_cast<std::uintptr_t>(grow);
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::free(grow);
  mallopt(M_TOP_PAD, 16 << 20);  // later growth in 16 MiB steps (4 KiB pages)
  // malloc wrote a chunk header just past the block, which faulted in a 4 KiB page there:
  // huge pages start at the first 2 MiB boundary after it.
  const std::uintptr_t first = (start + kHugePage + 64 + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = end & ~(kHugePage - 1);
  if (last <= first + kHugePage || madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE) != 0) return;
  // New blocks come from the low end of the free top: one block kept for the life of the
  // process fills the 4 KiB-page part below `first` (address space only: it is never touched
  // beyond its header), so what the program allocates next lands in huge pages.
  below_huge_pages = std::malloc(first - start - 64);
  large_blocks_in_huge_pages = true;
}

void share_main_heap() { mallopt(M_ARENA_MAX, 1); }

}  // namespace mocapz::cli

// The program's operator new (the standard's replaceable one: every other form reaches it, and
// every delete is free()): a large block's whole 2 MiB pages advised as huge pages before
// anything touches them. Not defined under AddressSanitizer, whose own operator new pairs its
// allocations with its delete.
#if !defined(__SANITIZE_ADDRESS__)
void* operator new(std::size_t size) {
  using namespace mocapz::cli;
  // (A size within 2 MiB of the largest would wrap when rounded up: malloc refuses it below.)
  if (size >= std::size_t{kMmapThreshold} && size <= SIZE_MAX - kHugePage && large_blocks_in_huge_pages) {
    // A fresh mapping, the block at a 2 MiB boundary in it (malloc's header in the untouched
    // page before), so every page of the block can be a huge one.
    const std::size_t rounded = (size + kHugePage - 1) & ~(kHugePage - 1);
    if (void* p = std::aligned_alloc(kHugePage, rounded)) {
      madvise(p, rounded, MADV_HUGEPAGE);  // a hint: if refused, 4 KiB pages
      return p;
    }
  }
  for (;;) {
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}
#endif
