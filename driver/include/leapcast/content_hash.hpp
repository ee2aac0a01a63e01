// One content key for big arrays, shared by the prep cache's manifest and the renderer's grid
// cache, so that a volume read once is hashed once.
#pragma once

#include <cstddef>
#include <cstdint>

#include "leapcast/volume.hpp"

namespace leapcast {

// XXH3-64 of `bytes`, in 8 MiB chunks hashed in parallel and then hashed together in order (so
// the value does not depend on the threading).
uint64_t content_hash(const void* data, size_t bytes);
// content_hash() of the volume's HU values.
inline uint64_t volume_content_key(const Volume& v) {
  return content_hash(v.hu.data(), v.hu.size() * sizeof(int16_t));
}

}  // namespace leapcast
