// Classification unit: interpolated value -> LUT index; LUT word -> RGBA.
#pragma once

#include <cstdint>

#include "leapcast/dp/config.hpp"

namespace leapcast::dp {

// A colour/opacity in the accumulator format: Q0.AF, full scale 2^AF - 1.
struct Rgba {
  uint32_t r = 0, g = 0, b = 0, a = 0;
  bool operator==(const Rgba&) const = default;
};

// round(value / 2^VF), at most 4095: the nearest LUT entry.
uint16_t lut_index(uint32_t value, const DatapathConfig& cfg);

// A LUT word holds R, G, B, A right-aligned in 16-bit lanes (bits 0, 16, 32, 48) with
// lut_color_bits / lut_alpha_bits significant bits, full scale = all ones.
uint64_t pack_lut_word(uint32_t r, uint32_t g, uint32_t b, uint32_t a);

struct ClassifyOut {
  Rgba rgba;  // widened to AF bits by bit replication
  bool transparent =
      true;  // the LUT opacity is 0: the sample ends here (no gradient/shade/composite)
};
ClassifyOut classify(uint64_t lut_word, const DatapathConfig& cfg);

}  // namespace leapcast::dp
