// Ray set-up unit: pixel -> ray state (start, increment, clipped sample range, light vector).
#pragma once

#include <cstdint>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"

namespace leapcast::dp {

struct RaySetupIn {
  uint16_t px = 0, py = 0;  // pixel, row 0 at the top
  uint16_t img_w = 0, img_h = 0;
  Vec3i32 dims{0, 0, 0};
  Vec3i32 eye{0, 0, 0};       // Q15.16
  Vec3i32 dir_base{0, 0, 0};  // Q1.30
  Vec3i32 dir_du{0, 0, 0};    // Q1.30
  Vec3i32 dir_dv{0, 0, 0};    // Q1.30
  Vec3i32 org_du{0, 0, 0};    // Q7.24
  Vec3i32 org_dv{0, 0, 0};    // Q7.24
  Vec3u32 step_idx{0, 0, 0};  // Q8.24
};
RaySetupIn ray_setup_in(const FrameRegs& regs, uint16_t px, uint16_t py);

struct RayState {
  bool valid = false;       // the clipped sample range is not empty
  Vec3i64 origin{0, 0, 0};  // ray origin in index space, Q.24 (46 bits signed, the RTL's ORG_BITS)
  Vec3i32 inc{0, 0, 0};     // index-space increment per step, signed Q7.24
  Vec3i32 light{0, 0, 0};   // unit world direction of the ray, signed Q1.16 (|.| <= 65536)
  uint32_t i_begin = 0;     // first and last sample index strictly inside the support box
  uint32_t i_end = 0;       // (-1, n_a) on every axis; i_end < 2^sample_index_bits
};

// D = dir_base + mx dir_du + my dir_dv and origin = eye * 2^8 + mx org_du + my org_dv (Q.24),
// mx = 2px+1-W, my = H-2py-1 (64-bit, exact): a perspective frame has org_du = org_dv = 0, an
// orthographic one dir_du = dir_dv = 0. N = isqrt(|D|^2) (Q.30);
// inc_a = div_round(D_a * step_idx_a, N); light_a = div_round(D_a * 2^16, N). Sample i sits at
// position_at(origin, inc, i << 8); [i_begin, i_end] is found by exact floor/ceil divisions of
// the box bounds, so it is exactly the set of indices whose position is inside the box.
RayState ray_setup(const RaySetupIn& in, const DatapathConfig& cfg);

// Sample position in index space, signed Q.F (F = pos_frac_bits):
// floor((origin * 2^8 + t * inc) / 2^(32 - F)), t in Q.8 steps (t = i << 8 on the grid).
// Evaluated in 64-bit two's complement; exact for every t the ray loop reaches (t <= i_end << 8).
struct PositionIn {
  Vec3i64 origin{0, 0, 0};
  Vec3i32 inc{0, 0, 0};
  uint32_t t = 0;
};
[[gnu::always_inline]] inline Vec3i32 position_at(const PositionIn& in, const DatapathConfig& cfg) {
  Vec3i32 p{};
  const int s = 32 - cfg.pos_frac_bits;
  for (int a = 0; a < 3; ++a) {
    // Two's-complement wrap-around arithmetic (as the hardware adder does); exact in range.
    const uint64_t x =
        (uint64_t(in.origin[a]) << 8) + uint64_t(in.t) * uint64_t(int64_t(in.inc[a]));
    p[a] = int32_t(int64_t(x) >> s);  // floor: arithmetic shift (C++20)
  }
  return p;
}

}  // namespace leapcast::dp
