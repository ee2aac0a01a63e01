#include "leapcast/sc/rtl_units.hpp"

#include <stdexcept>

namespace leapcast::sc {

bool rtl_units_available() {
  return false;
}

std::unique_ptr<DatapathUnits> make_rtl_units() {
  throw std::runtime_error("this build has no Verilated datapath units (model/rtl_bridge)");
}

}  // namespace leapcast::sc
