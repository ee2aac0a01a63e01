// Large zeroed buffers without the cost of 4 KiB page faults. Private to host/prep.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace leapcast::prep::detail {

// On Linux, asks for transparent huge pages before the first touch: for a 10^8-voxel grid the
// page faults of a plain value-initialised vector cost more than generating the data.
template <typename T>
std::vector<T> zeroed(size_t count) {
  std::vector<T> v;
  v.reserve(count);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(v.data() + count) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
  v.resize(count);
  return v;
}

}  // namespace leapcast::prep::detail
