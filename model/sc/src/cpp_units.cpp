#include "leapcast/sc/units.hpp"

namespace leapcast::sc {

namespace {

class CppUnits final : public DatapathUnits {
 public:
  explicit CppUnits(const dp::DatapathConfig& cfg) : cfg_(cfg) { cfg_.validate(); }
  std::string name() const override { return "cpp"; }

  dp::RayState ray_setup(const dp::RaySetupIn& in) override { return dp::ray_setup(in, cfg_); }
  dp::Vec3i32 position_at(const dp::PositionIn& in) override { return dp::position_at(in, cfg_); }
  dp::AddressOut sample_address(const dp::AddressIn& in) override {
    return dp::sample_address(in, cfg_);
  }
  std::array<uint16_t, 8> gather_corners(const dp::AddressOut& addr,
                                         const std::array<uint16_t, 8>& bank_data) override {
    return dp::gather_corners(addr, bank_data);
  }
  dp::Vec3i32 neighbour_position(const dp::Vec3i32& pos, int axis, int sign) override {
    return dp::neighbour_position(pos, axis, sign, cfg_);
  }
  dp::SkipAddressOut skip_address(const dp::SkipAddressIn& in) override {
    return dp::skip_address(in, cfg_);
  }
  dp::SkipOut skip(const dp::SkipIn& in) override { return dp::skip(in); }
  dp::TrilinearOut trilinear(const dp::TrilinearIn& in) override { return dp::trilinear(in, cfg_); }
  uint16_t lut_index(uint32_t value) override { return dp::lut_index(value, cfg_); }
  dp::ClassifyOut classify(uint64_t lut_word) override { return dp::classify(lut_word, cfg_); }
  dp::Grad3 gradient_central(const dp::GradCentralIn& in) override {
    return dp::gradient_central(in);
  }
  dp::Grad3 gradient_cell(const dp::GradCellIn& in) override { return dp::gradient_cell(in, cfg_); }
  dp::ShadeCosOut shade_cosine(const dp::ShadeCosIn& in) override {
    return dp::shade_cosine(in, cfg_);
  }
  dp::Rgba shade(const dp::ShadeIn& in) override { return dp::shade(in, cfg_); }
  dp::CompositeOut composite(const dp::CompositeIn& in) override { return dp::composite(in, cfg_); }
  std::array<uint8_t, 4> pixel_of(const dp::Acc& acc) override { return dp::pixel_of(acc, cfg_); }

 private:
  dp::DatapathConfig cfg_;
};

}  // namespace

std::unique_ptr<DatapathUnits> make_cpp_units(const dp::DatapathConfig& cfg) {
  return std::make_unique<CppUnits>(cfg);
}

}  // namespace leapcast::sc
