// Classification unit: interpolated value -> LUT index; LUT word -> RGBA.
#pragma once

#include <algorithm>
#include <cstdint>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

// A colour/opacity in the accumulator format: Q0.AF, full scale 2^AF - 1.
struct Rgba {
  uint32_t r = 0, g = 0, b = 0, a = 0;
  bool operator==(const Rgba&) const = default;
};

// round(value / 2^VF), at most 4095: the nearest LUT entry. (lut_index and classify are
// defined here so that the exact backend's ray loop inlines them.)
[[gnu::always_inline]] inline uint16_t lut_index(uint32_t value, const DatapathConfig& cfg) {
  constexpr uint32_t kMax = (1u << hw::kLutEntriesLog2) - 1;
  const uint32_t idx =
      cfg.value_frac_bits > 0 ? uint32_t(round_shift(value, cfg.value_frac_bits)) : value;
  return uint16_t(std::min(idx, kMax));
}

// A LUT word holds R, G, B, A right-aligned in 16-bit lanes (bits 0, 16, 32, 48) with
// lut_color_bits / lut_alpha_bits significant bits, full scale = all ones.
uint64_t pack_lut_word(uint32_t r, uint32_t g, uint32_t b, uint32_t a);

struct ClassifyOut {
  Rgba rgba;  // widened to AF bits by bit replication
  bool transparent =
      true;  // the LUT opacity is 0: the sample ends here (no gradient/shade/composite)
};
[[gnu::always_inline]] inline ClassifyOut classify(uint64_t word, const DatapathConfig& cfg) {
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
