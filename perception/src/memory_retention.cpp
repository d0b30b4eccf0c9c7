#include "easel/perception/memory_retention.hpp"

#include <climits>
#include <cstdint>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdlib>
#endif

namespace easel::perception {

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
// glibc's documented default for M_TOP_PAD, restored once the heap has been grown.
constexpr int kDefaultTopPad = 128 * 1024;

// Grows the main heap once by `bytes` (address space only: nothing is touched) and marks the new
// part for transparent huge pages. The main thread's image buffers then fault in 2 MiB at a time
// instead of 4 KiB: on a paravirtualised VM a first touch of a 4 KiB page costs several
// microseconds, so a fresh process spent tens of milliseconds of its first job in page faults
// (docs/performance.md, "Page faults of a fresh process").
bool grow_heap_with_huge_pages(std::size_t bytes) {
  // Below the mmap threshold, so the block comes from the heap; the top pad grows the heap by the
  // rest in the same sbrk. The block and the pad stay as free space once the block is freed
  // (the trim threshold is larger than both).
  const std::size_t block_bytes = bytes / 8;
  const std::size_t pad_bytes = bytes - block_bytes;
  if (pad_bytes > static_cast<std::size_t>(INT_MAX)) return false;
  const auto old_break = reinterpret_cast<std::uintptr_t>(sbrk(0));
  if (mallopt(M_TOP_PAD, static_cast<int>(pad_bytes)) != 1) return false;
  void* block = std::malloc(block_bytes);
  const auto new_break = reinterpret_cast<std::uintptr_t>(sbrk(0));
  (void)mallopt(M_TOP_PAD, kDefaultTopPad);
  const auto at = reinterpret_cast<std::uintptr_t>(block);
  std::free(block);
  // The block starts in the old top of the heap; what the heap grew by is new and untouched.
  // Anything else (the heap could not grow and malloc mapped the block elsewhere) is left alone.
  if (block == nullptr || new_break <= old_break || at >= new_break) return false;
  const std::uintptr_t first = (old_break + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = new_break & ~(kHugePage - 1);
  if (last <= first) return false;
  return madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE) == 0;
}

}  // namespace
#endif

bool retain_freed_memory(const MemoryRetention& retention) {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  if (retention.mmap_threshold_bytes > static_cast<std::size_t>(INT_MAX) ||
      retention.trim_threshold_bytes > static_cast<std::size_t>(INT_MAX)) {
    return false;
  }
  // Setting either also switches off glibc's dynamic threshold, which would otherwise raise
  // them only after the first large block was freed, and trim again below it.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(retention.mmap_threshold_bytes)) != 1 ||
      mallopt(M_TRIM_THRESHOLD, static_cast<int>(retention.trim_threshold_bytes)) != 1) {
    return false;
  }
  // Once per process: a second call would only add address space. Huge pages are an
  // optimisation, so a kernel without them (madvise failing) does not make this call fail.
  static const bool grown = retention.huge_page_heap_bytes > 0 &&
                            retention.huge_page_heap_bytes < retention.trim_threshold_bytes &&
                            grow_heap_with_huge_pages(retention.huge_page_heap_bytes);
  (void)grown;
  return true;
#else
  (void)retention;
  return false;
#endif
}

}  // namespace easel::perception
