#include "leapcast/dp/skip.hpp"

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

SkipAddressOut skip_address(const SkipAddressIn& in, const DatapathConfig& cfg) {
  SkipAddressOut out;
  Vec3i32 v{};
  out.inside = nearest_voxel(in.pos, in.dims, cfg, v);
  if (out.inside) {
    out.bank = bank_of(v[0], v[1], v[2]);
    out.addr = bank_address(v[0], v[1], v[2], in.dims);
  }
  return out;
}

SkipOut skip(const SkipIn& in) {
  constexpr int kShift = hw::kDsFracBits + hw::kInvStepFracBits;
  SkipOut out;
  if (!in.ds_valid) return out;
  if (in.mode == LeapMode::kLossless) {
    if (in.ds <= in.margin) return out;
    out.advance = uint32_t((uint64_t(in.ds - in.margin) * in.inv_step) >> kShift);
  } else if (in.mode == LeapMode::kPaper) {
    const uint64_t dt = (uint64_t(in.ds) * in.inv_step) >> (kShift - hw::kPaperTFracBits);
    if (dt >= (uint64_t(1) << hw::kPaperTFracBits)) out.advance = uint32_t(dt);
  }
  return out;
}

}  // namespace leapcast::dp
