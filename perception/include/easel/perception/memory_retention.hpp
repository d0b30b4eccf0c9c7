#pragma once
// The process's allocator policy for image work. A 640×480 float Lab image is 3.7 MB: glibc serves
// such blocks with mmap, or returns them to the kernel when the top of the heap is freed, so every
// call of an image function pays page faults for fresh zeroed pages — on a paravirtualised VM
// three quarters of a CIFS call (docs/perception-cifs.md, "Speed after the bucket queues and
// allocator retention"). Executables that process image
// after image (the CLI, the server, the benchmarks) call this once at start; libraries never do.

#include <cstddef>

namespace easel::perception {

struct MemoryRetention {
  /// Blocks up to this size come from the heap instead of their own mapping (glibc's maximum is
  /// 32 MiB on 64-bit). Default: 32 MiB.
  std::size_t mmap_threshold_bytes = std::size_t{32} << 20;
  /// Free memory at the top of a heap is kept up to this size instead of being returned to the
  /// kernel. Default: 256 MiB (bounds the RSS that freed temporaries can hold).
  std::size_t trim_threshold_bytes = std::size_t{256} << 20;
  /// The main heap is grown once by this much address space, marked for transparent huge pages
  /// (MADV_HUGEPAGE), so the main thread's first touches of image buffers fault 2 MiB at a time.
  /// 0 leaves the heap as it is; it must be below `trim_threshold_bytes` (or it would be trimmed
  /// at once). Default: 128 MiB (the sample job's heap peaks at ~42 MiB).
  std::size_t huge_page_heap_bytes = std::size_t{128} << 20;
};

/// Applies `retention` to the C library's allocator (glibc's mallopt). Returns false, changing
/// nothing, when the allocator does not support it (another C library, a sanitizer's allocator) or
/// refuses the values.
bool retain_freed_memory(const MemoryRetention& retention = {});

}  // namespace easel::perception
