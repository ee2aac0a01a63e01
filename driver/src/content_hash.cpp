#include "leapcast/content_hash.hpp"

#include <algorithm>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xxhash.h>

namespace leapcast {

uint64_t content_hash(const void* data, size_t bytes) {
  constexpr size_t kChunk = size_t(8) << 20;  // the grid files' checksum chunk too
  const size_t chunks = (bytes + kChunk - 1) / kChunk;
  std::vector<uint64_t> part(chunks);
  const auto* p = static_cast<const unsigned char*>(data);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const auto& r) {
    for (size_t c = r.begin(); c != r.end(); ++c) {
      const size_t b = c * kChunk;
      part[c] = XXH3_64bits(p + b, std::min(kChunk, bytes - b));
    }
  });
  return XXH3_64bits(part.data(), part.size() * sizeof(uint64_t));
}

}  // namespace leapcast
