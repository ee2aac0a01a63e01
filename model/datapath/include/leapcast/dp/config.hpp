// The widths of the datapath that the accuracy study sweeps. The RTL fixes them at the defaults,
// which come from the generated hardware configuration.
#pragma once

#include "leapcast/hw/config.hpp"

namespace leapcast::dp {

struct DatapathConfig {
  int pos_frac_bits = hw::kPosFracBits;      // F: sample position fraction, [8, 20]
  int weight_bits = hw::kWeightBits;         // W: interpolation weights, [1, min(F, 12)]
  int value_frac_bits = hw::kValueFracBits;  // VF: interpolated value fraction, [0, 12]
  int lut_color_bits = hw::kLutColorBits;    // RGB bits per LUT entry, [1, 16]
  int lut_alpha_bits = hw::kLutAlphaBits;    // opacity bits per LUT entry, [1, 16]
  int acc_frac_bits = hw::kAccFracBits;      // AF: colour/opacity fraction, [8, 24]

  // Throws std::invalid_argument naming the first width outside its range.
  void validate() const;
  bool operator==(const DatapathConfig&) const = default;
};

}  // namespace leapcast::dp
