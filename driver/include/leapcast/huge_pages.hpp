// Large buffers without the cost of 4 KiB page faults: on a 10^8-voxel grid the page faults of a
// plain value-initialised vector cost more than a pass that fills it. The one place that asks
// Linux for transparent huge pages; elsewhere the hint is a no-op.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace leapcast {

inline constexpr size_t kHugePage = size_t{2} << 20;

// Asks for huge pages over the whole 2 MiB pages inside [data, data + bytes), before their first
// touch. Only a hint: without huge pages the memory works the same, with more TLB misses.
inline void advise_huge_pages(const void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  const auto begin = reinterpret_cast<uintptr_t>(data);
  const uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t last = (begin + bytes) & ~(kHugePage - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// `count` zero values, their pages advised before the zeroing touches them.
template <typename T>
std::vector<T> zeroed(size_t count) {
  std::vector<T> v;
  v.reserve(count);
  advise_huge_pages(v.data(), count * sizeof(T));
  v.resize(count);
  return v;
}

}  // namespace leapcast
