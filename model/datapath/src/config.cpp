#include "leapcast/dp/config.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace leapcast::dp {

namespace {
void check(const char* name, int value, int lo, int hi) {
  if (value < lo || value > hi) {
    throw std::invalid_argument(std::string("datapath config: ") + name + " must be in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(value));
  }
}
}  // namespace

void DatapathConfig::validate() const {
  check("pos_frac_bits", pos_frac_bits, 8, 20);
  check("weight_bits", weight_bits, 1, std::min(pos_frac_bits, 12));
  check("value_frac_bits", value_frac_bits, 0, 12);
  check("lut_color_bits", lut_color_bits, 1, 16);
  check("lut_alpha_bits", lut_alpha_bits, 1, 16);
  check("acc_frac_bits", acc_frac_bits, 8, 24);
}

}  // namespace leapcast::dp
