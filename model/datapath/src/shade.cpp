#include "leapcast/dp/shade.hpp"

#include <algorithm>
#include <cmath>

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

namespace {
constexpr int kSpecLog2 = hw::kSpecLutLog2;
constexpr int kCosFrac = hw::kShadeFracBits;
constexpr int kCoefFrac = hw::kLightCoefFracBits;
constexpr uint32_t kCosOne = 1u << kCosFrac;
}  // namespace

ShadeCosOut shade_cosine(const ShadeCosIn& in, const DatapathConfig& cfg) {
  int64_t gw[3];
  uint64_t sumsq = 0;
  int64_t dot = 0;
  for (int a = 0; a < 3; ++a) {
    gw[a] = trunc_shift(int64_t(in.g[a]) * int64_t(in.grad_scale[a]), 8 + cfg.value_frac_bits);
    sumsq += uint64_t(gw[a] * gw[a]);
    dot += gw[a] * int64_t(in.light[a]);
  }
  ShadeCosOut out;
  const uint64_t n = isqrt64(sumsq << 16);
  if (n == 0) {
    out.cos = kCosOne;
  } else {
    const uint64_t mag = dot < 0 ? uint64_t(0) - uint64_t(dot) : uint64_t(dot);
    out.cos = uint32_t(std::min<uint64_t>(kCosOne, (mag << 8) / n));
  }
  out.spec_index = uint16_t(out.cos >> (kCosFrac - kSpecLog2));
  out.spec_frac = uint8_t(out.cos & ((1u << (kCosFrac - kSpecLog2)) - 1));
  return out;
}

Rgba shade(const ShadeIn& in, const DatapathConfig& cfg) {
  if (in.mode == ShadeMode::kNone) return in.rgba;
  const int af = cfg.acc_frac_bits;
  const uint64_t full = (uint64_t(1) << af) - 1;
  const uint64_t diffuse =
      uint64_t(in.ka) + round_shift(uint64_t(in.kd) * in.cos, kCosFrac);  // Q.12
  uint64_t spec_term = 0;
  if (in.mode == ShadeMode::kPhong) {
    const int64_t lo = in.spec_lo, hi = in.spec_hi;
    const int frac_bits = kCosFrac - kSpecLog2;
    const int64_t spec =
        lo + div_round((hi - lo) * int64_t(in.spec_frac), int64_t(1) << frac_bits);  // Q.16
    spec_term = round_shift(uint64_t(in.ks) * uint64_t(std::max<int64_t>(spec, 0)),
                            kCoefFrac + kCosFrac - af);
  }
  auto channel = [&](uint32_t c) {
    const uint64_t v = round_shift(uint64_t(c) * diffuse, kCoefFrac) + spec_term;
    return uint32_t(std::min(v, full));
  };
  return {channel(in.rgba.r), channel(in.rgba.g), channel(in.rgba.b), in.rgba.a};
}

std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1> make_spec_lut(double shininess) {
  std::array<uint32_t, (1u << kSpecLog2) + 1> lut{};
  for (size_t j = 0; j < lut.size(); ++j) {
    const double c = double(j) / double(1u << kSpecLog2);
    lut[j] = uint32_t(std::lround(std::pow(c, shininess) * double(kCosOne)));
  }
  return lut;
}

}  // namespace leapcast::dp
