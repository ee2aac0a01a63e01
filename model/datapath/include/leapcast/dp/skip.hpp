// Skip unit: the leap decision from the distance field.
#pragma once

#include <cstdint>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"

namespace leapcast::dp {

// The voxel nearest a sample position, floor(pos + 1/2) per axis, and its distance-memory word.
struct SkipAddressIn {
  Vec3i32 pos{0, 0, 0};  // Q.F
  Vec3i32 dims{0, 0, 0};
};
struct SkipAddressOut {
  bool inside = false;  // the nearest voxel is inside the volume (otherwise never leap)
  uint8_t bank = 0;
  uint32_t addr = 0;
};
SkipAddressOut skip_address(const SkipAddressIn& in, const DatapathConfig& cfg);

struct SkipIn {
  LeapMode mode = LeapMode::kPure;
  bool ds_valid = false;  // lossless: the nearest voxel is inside; paper: always true
  uint16_t ds = 0;  // Q10.6 mm: the nearest voxel's word (lossless) or the interpolated Ds (paper)
  uint32_t margin = 0;    // Q10.6 mm (lossless only)
  uint32_t inv_step = 0;  // floor(2^16 / step_eff_mm)
};
struct SkipOut {
  // 0: take a sample here. Lossless: leap this many whole steps,
  // floor((ds - margin) * inv_step / 2^22). Paper: leap this many 1/256 steps,
  // floor(ds * inv_step / 2^14), only when that is at least one step (ds >= step).
  uint32_t advance = 0;
};
SkipOut skip(const SkipIn& in);

}  // namespace leapcast::dp
