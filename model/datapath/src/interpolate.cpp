#include "leapcast/dp/interpolate.hpp"

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

TrilinearOut trilinear(const TrilinearIn& in, const DatapathConfig& cfg) {
  const int wb = cfg.weight_bits;
  const int64_t one = int64_t(1) << wb;
  // Lerp in x, then y, then z, each exact: a*2^W + (b - a)*w stays within [min, max] * 2^W.
  auto lerp = [one](int64_t a, int64_t b, int64_t w) { return a * one + (b - a) * w; };
  const int64_t wx = in.w[0], wy = in.w[1], wz = in.w[2];
  const auto& c = in.corners;
  const int64_t x00 = lerp(c[0], c[1], wx), x10 = lerp(c[2], c[3], wx);
  const int64_t x01 = lerp(c[4], c[5], wx), x11 = lerp(c[6], c[7], wx);
  const int64_t y0 = lerp(x00, x10, wy), y1 = lerp(x01, x11, wy);
  const int64_t exact = lerp(y0, y1, wz);  // Q.3W, at most 16 + 36 bits
  const int drop = 3 * wb - in.out_frac_bits;
  TrilinearOut out;
  if (drop > 0) {
    out.value = uint32_t(round_shift(uint64_t(exact), drop));
  } else {
    out.value = uint32_t(uint64_t(exact) << -drop);
  }
  return out;
}

}  // namespace leapcast::dp
