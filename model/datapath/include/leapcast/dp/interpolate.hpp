// Trilinear interpolation unit (voxel values, and distance words in paper mode).
#pragma once

#include <array>
#include <cstdint>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

struct TrilinearIn {
  std::array<uint16_t, 8> corners{};   // c = dx | dy<<1 | dz<<2, up to 16 bits each
  std::array<uint16_t, 3> w{0, 0, 0};  // W-bit weights toward the +1 corner
  int out_frac_bits = 0;               // fraction bits of the result (VF for values, 0 for Ds)
};
struct TrilinearOut {
  // round(exact * 2^out_frac / 2^(3W)), exact = the 16+3W-bit product-sum computed without loss.
  // Never above the largest corner nor below the smallest (times 2^out_frac).
  uint32_t value = 0;
};
// Defined here so that the exact backend's ray loop inlines it (it runs once per sample).
[[gnu::always_inline]] inline TrilinearOut trilinear(const TrilinearIn& in,
                                                     const DatapathConfig& cfg) {
  const int wb = cfg.weight_bits;
  const int64_t one = int64_t(1) << wb;
  // Lerp in x, then y, then z, each exact: a*2^W + (b - a)*w stays within [min, max] * 2^W.
  auto lerp = [one](int64_t a, int64_t b, int64_t w) { return a * one + (b - a) * w; };
  const int64_t wx = in.w[0], wy = in.w[1], wz = in.w[2];
  const auto& c = in.corners;
  const int64_t x00 = lerp(c[0], c[1], wx), x10 = lerp(c[2], c[3], wx);
  const int64_t x01 = lerp(c[4], c[5], wx), x11 = lerp(c[6], c[7], wx);
  const int64_t y0 = lerp(x00, x10, wy), y1 = lerp(x01, x11, wy);
  const int64_t exact = lerp(y0, y1, wz);  // Q.3W, at most 16 + 36 bits
  const int drop = 3 * wb - in.out_frac_bits;
  TrilinearOut out;
  if (drop > 0) {
    out.value = uint32_t(round_shift(uint64_t(exact), drop));
  } else {
    out.value = uint32_t(uint64_t(exact) << -drop);
  }
  return out;
}

}  // namespace leapcast::dp
