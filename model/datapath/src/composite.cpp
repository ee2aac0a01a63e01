#include "leapcast/dp/composite.hpp"

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

CompositeOut composite(const CompositeIn& in, const DatapathConfig& cfg) {
  const int af = cfg.acc_frac_bits;
  const uint64_t one = uint64_t(1) << af;
  CompositeOut out;
  out.acc = in.acc;
  const uint64_t t = round_shift((one - in.acc.a) * in.sample.a, af);
  out.acc.a = uint32_t(in.acc.a + t);
  out.acc.r = uint32_t(in.acc.r + round_shift(t * in.sample.r, af));
  out.acc.g = uint32_t(in.acc.g + round_shift(t * in.sample.g, af));
  out.acc.b = uint32_t(in.acc.b + round_shift(t * in.sample.b, af));
  out.terminate = in.ert && out.acc.a >= in.ert_threshold;
  return out;
}

std::array<uint8_t, 4> pixel_of(const Acc& acc, const DatapathConfig& cfg) {
  const int af = cfg.acc_frac_bits;
  auto px = [af](uint32_t v) {
    const uint64_t p = round_shift(uint64_t(v) * 255, af);
    return uint8_t(p > 255 ? 255 : p);
  };
  return {px(acc.r), px(acc.g), px(acc.b), px(acc.a)};
}

}  // namespace leapcast::dp
