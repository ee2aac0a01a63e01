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
// The layout-free part of skip_address: the nearest voxel floor(pos + 1/2), and whether it is
// inside the volume.
inline bool nearest_voxel(const Vec3i32& pos, const Vec3i32& dims, const DatapathConfig& cfg,
                          Vec3i32& v) {
  const int f = cfg.pos_frac_bits;
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    v[a] = int32_t((int64_t(pos[a]) + (int64_t(1) << (f - 1))) >> f);
    inside = inside && v[a] >= 0 && v[a] < dims[a];
  }
  return inside;
}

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
