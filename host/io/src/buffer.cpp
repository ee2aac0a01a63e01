#include "buffer.hpp"

#include <sys/mman.h>

#include <new>

namespace leapcast::io::detail {

namespace {

constexpr size_t kHuge = size_t{2} << 20;

void advise_huge(const void* data, size_t bytes) {
  if (bytes < 2 * kHuge) return;
  const auto begin = reinterpret_cast<uintptr_t>(data);
  const uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

}  // namespace

ByteBuffer allocate_bytes(size_t size) {
  const size_t rounded = (size + kHuge - 1) / kHuge * kHuge;
  void* p = size >= 2 * kHuge ? std::aligned_alloc(kHuge, rounded) : std::malloc(size ? size : 1);
  if (p == nullptr) throw std::bad_alloc();
  advise_huge(p, size);
  return ByteBuffer(static_cast<unsigned char*>(p));
}

void allocate_voxels(std::vector<int16_t>& hu, size_t count) {
  hu.clear();
  hu.reserve(count);
  advise_huge(hu.data(), count * sizeof(int16_t));
  hu.resize(count);
}

}  // namespace leapcast::io::detail
