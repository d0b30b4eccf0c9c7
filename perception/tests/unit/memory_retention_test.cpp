#include "easel/perception/memory_retention.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace easel::perception {
namespace {

TEST(MemoryRetention, RefusesThresholdsTheAllocatorCannotTake) {
  MemoryRetention too_large;
  too_large.trim_threshold_bytes = std::numeric_limits<std::size_t>::max();
  EXPECT_FALSE(retain_freed_memory(too_large));
}

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
// With retention an 8 MiB block comes from the heap, not a mapping of its own, and stays there as
// free space once freed (ready for the next image); glibc's defaults map a first block of that
// size and unmap it on free. Measured relative to the moment of the call, so the tests that ran
// before in this process do not matter.
TEST(MemoryRetention, KeepsAFreedLargeBlockInTheHeap) {
  ASSERT_TRUE(retain_freed_memory());
  constexpr std::size_t kBytes = std::size_t{8} << 20;
  const auto mapped_before = mallinfo2().hblkhd;
  auto* block = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  const auto during = mallinfo2();
  EXPECT_LT(during.hblkhd, mapped_before + kBytes / 2) << "served by a mapping of its own";
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, during.fordblks + kBytes / 2) << "given back to the kernel";
}

// The bytes of the process's heap mappings whose flags include `hg` (MADV_HUGEPAGE).
std::size_t heap_bytes_marked_for_huge_pages() {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool in_heap = false;
  std::size_t size_kb = 0;
  std::size_t marked = 0;
  while (std::getline(smaps, line)) {
    if (line.find("[heap]") != std::string::npos) {
      in_heap = true;
    } else if (in_heap && line.rfind("Size:", 0) == 0) {
      std::istringstream(line.substr(5)) >> size_kb;
    } else if (in_heap && line.rfind("VmFlags:", 0) == 0) {
      if ((line + " ").find(" hg ") != std::string::npos) marked += size_kb << 10;
      in_heap = false;
    }
  }
  return marked;
}

// The first call grows the main heap by huge_page_heap_bytes of untouched address space marked
// for transparent huge pages (all but the partial 2 MiB pages at its ends); without the mark the
// main thread's image buffers fault in 4 KiB at a time.
TEST(MemoryRetention, MarksTheGrownHeapForHugePages) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.empty() || modes.find("[never]") != std::string::npos) {
    GTEST_SKIP() << "transparent huge pages are off on this kernel";
  }
  ASSERT_TRUE(retain_freed_memory());
  const MemoryRetention defaults;
  EXPECT_GE(heap_bytes_marked_for_huge_pages(),
            defaults.huge_page_heap_bytes - (std::size_t{4} << 20));
}
#else
TEST(MemoryRetention, IsUnavailableUnderSanitizersAndOtherLibraries) {
  EXPECT_FALSE(retain_freed_memory());
}
#endif

}  // namespace
}  // namespace easel::perception
