// The datapath units as the pipeline stages see them. Every method has the signature of the
// model/datapath unit function of the same name; an implementation either calls that function
// (CppUnits) or drives the Verilated SystemVerilog unit of the same name (model/rtl_bridge).
// The stages hold a pointer to one implementation, chosen per frame without re-elaboration.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "leapcast/dp/datapath.hpp"

namespace leapcast::sc {

class DatapathUnits {
 public:
  virtual ~DatapathUnits() = default;
  virtual std::string name() const = 0;

  virtual dp::RayState ray_setup(const dp::RaySetupIn& in) = 0;
  virtual dp::Vec3i32 position_at(const dp::PositionIn& in) = 0;
  virtual dp::AddressOut sample_address(const dp::AddressIn& in) = 0;
  virtual std::array<uint16_t, 8> gather_corners(const dp::AddressOut& addr,
                                                 const std::array<uint16_t, 8>& bank_data) = 0;
  virtual dp::Vec3i32 neighbour_position(const dp::Vec3i32& pos, int axis, int sign) = 0;
  virtual dp::SkipAddressOut skip_address(const dp::SkipAddressIn& in) = 0;
  virtual dp::SkipOut skip(const dp::SkipIn& in) = 0;
  virtual dp::TrilinearOut trilinear(const dp::TrilinearIn& in) = 0;
  virtual uint16_t lut_index(uint32_t value) = 0;
  virtual dp::ClassifyOut classify(uint64_t lut_word) = 0;
  virtual dp::Grad3 gradient_central(const dp::GradCentralIn& in) = 0;
  virtual dp::Grad3 gradient_cell(const dp::GradCellIn& in) = 0;
  virtual dp::ShadeCosOut shade_cosine(const dp::ShadeCosIn& in) = 0;
  virtual dp::Rgba shade(const dp::ShadeIn& in) = 0;
  virtual dp::CompositeOut composite(const dp::CompositeIn& in) = 0;
  virtual std::array<uint8_t, 4> pixel_of(const dp::Acc& acc) = 0;
};

// The model/datapath functions, at the default widths the RTL is built with.
std::unique_ptr<DatapathUnits> make_cpp_units(const dp::DatapathConfig& cfg = {});

}  // namespace leapcast::sc
