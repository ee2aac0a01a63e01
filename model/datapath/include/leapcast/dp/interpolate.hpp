// Trilinear interpolation unit (voxel values, and distance words in paper mode).
#pragma once

#include <array>
#include <cstdint>

#include "leapcast/dp/config.hpp"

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
TrilinearOut trilinear(const TrilinearIn& in, const DatapathConfig& cfg);

}  // namespace leapcast::dp
