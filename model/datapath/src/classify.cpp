#include "leapcast/dp/classify.hpp"

#include <algorithm>

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

uint16_t lut_index(uint32_t value, const DatapathConfig& cfg) {
  constexpr uint32_t kMax = (1u << hw::kLutEntriesLog2) - 1;
  const uint32_t idx =
      cfg.value_frac_bits > 0 ? uint32_t(round_shift(value, cfg.value_frac_bits)) : value;
  return uint16_t(std::min(idx, kMax));
}

uint64_t pack_lut_word(uint32_t r, uint32_t g, uint32_t b, uint32_t a) {
  constexpr uint64_t kLane = 0xFFFF;
  return (uint64_t(r) & kLane) | ((uint64_t(g) & kLane) << 16) | ((uint64_t(b) & kLane) << 32) |
         ((uint64_t(a) & kLane) << 48);
}

ClassifyOut classify(uint64_t word, const DatapathConfig& cfg) {
  auto lane = [word](int i, int bits) {
    return uint32_t((word >> (16 * i)) & ((uint64_t(1) << bits) - 1));
  };
  const int af = cfg.acc_frac_bits;
  ClassifyOut out;
  out.rgba.r = replicate_bits(lane(0, cfg.lut_color_bits), cfg.lut_color_bits, af);
  out.rgba.g = replicate_bits(lane(1, cfg.lut_color_bits), cfg.lut_color_bits, af);
  out.rgba.b = replicate_bits(lane(2, cfg.lut_color_bits), cfg.lut_color_bits, af);
  const uint32_t a = lane(3, cfg.lut_alpha_bits);
  out.rgba.a = replicate_bits(a, cfg.lut_alpha_bits, af);
  out.transparent = a == 0;
  return out;
}

}  // namespace leapcast::dp
