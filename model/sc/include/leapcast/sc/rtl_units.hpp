// The datapath units as Verilated SystemVerilog (model/rtl_bridge), behind the same interface
// as the C++ units, so a frame can run on either without re-elaborating the SystemC model.
#pragma once

#include <memory>

#include "leapcast/sc/units.hpp"

namespace leapcast::sc {

// Whether this build has the Verilated units.
bool rtl_units_available();
// Throws std::runtime_error when !rtl_units_available().
std::unique_ptr<DatapathUnits> make_rtl_units();

}  // namespace leapcast::sc
