#include "leapcast/sc/rtl_units.hpp"

#include <stdexcept>

#ifdef LEAPCAST_HAVE_RTL_BRIDGE
#include "leapcast/rtl/units.hpp"
#endif

namespace leapcast::sc {

#ifdef LEAPCAST_HAVE_RTL_BRIDGE

namespace {

// Every unit that has an RTL implementation runs on it; ray set-up, sample stepping, corner
// gathering and neighbour offsets have none (they are wiring and the ray generator, which the
// RTL has no unit for) and stay on the C++ functions.
class RtlUnits final : public DatapathUnits {
 public:
  RtlUnits() : cpp_(make_cpp_units()) {}
  std::string name() const override { return "rtl"; }

  dp::RayState ray_setup(const dp::RaySetupIn& in) override { return cpp_->ray_setup(in); }
  dp::Vec3i32 position_at(const dp::PositionIn& in) override { return cpp_->position_at(in); }
  dp::AddressOut sample_address(const dp::AddressIn& in) override { return addr_.eval(in); }
  std::array<uint16_t, 8> gather_corners(const dp::AddressOut& addr,
                                         const std::array<uint16_t, 8>& bank_data) override {
    return cpp_->gather_corners(addr, bank_data);
  }
  dp::Vec3i32 neighbour_position(const dp::Vec3i32& pos, int axis, int sign) override {
    return cpp_->neighbour_position(pos, axis, sign);
  }
  dp::SkipAddressOut skip_address(const dp::SkipAddressIn& in) override {
    return skip_addr_.eval(in);
  }
  dp::SkipOut skip(const dp::SkipIn& in) override { return skip_.eval(in); }
  dp::TrilinearOut trilinear(const dp::TrilinearIn& in) override { return tri_.eval(in); }
  uint16_t lut_index(uint32_t value) override { return lut_index_.eval(value); }
  dp::ClassifyOut classify(uint64_t lut_word) override { return classify_.eval(lut_word); }
  dp::Grad3 gradient_central(const dp::GradCentralIn& in) override { return central_.eval(in); }
  dp::Grad3 gradient_cell(const dp::GradCellIn& in) override { return cell_.eval(in); }
  dp::ShadeCosOut shade_cosine(const dp::ShadeCosIn& in) override { return cos_.eval(in); }
  dp::Rgba shade(const dp::ShadeIn& in) override { return shade_.eval(in); }
  dp::CompositeOut composite(const dp::CompositeIn& in) override { return comp_.eval(in); }
  std::array<uint8_t, 4> pixel_of(const dp::Acc& acc) override { return pixel_.eval(acc); }

 private:
  std::unique_ptr<DatapathUnits> cpp_;
  rtl::RtlSampleAddress addr_;
  rtl::RtlSkipAddress skip_addr_;
  rtl::RtlSkip skip_;
  rtl::RtlTrilinear tri_;
  rtl::RtlLutIndex lut_index_;
  rtl::RtlClassify classify_;
  rtl::RtlGradientCentral central_;
  rtl::RtlGradientCell cell_;
  rtl::RtlShadeCosine cos_;
  rtl::RtlShade shade_;
  rtl::RtlComposite comp_;
  rtl::RtlPixel pixel_;
};

}  // namespace

bool rtl_units_available() {
  return true;
}
std::unique_ptr<DatapathUnits> make_rtl_units() {
  return std::make_unique<RtlUnits>();
}

#else

bool rtl_units_available() {
  return false;
}
std::unique_ptr<DatapathUnits> make_rtl_units() {
  throw std::runtime_error("this build has no Verilated datapath units (model/rtl_bridge)");
}

#endif

}  // namespace leapcast::sc
