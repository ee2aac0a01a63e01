#include "leapcast/dp/gradient.hpp"

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

Grad3 gradient_central(const GradCentralIn& in) {
  Grad3 g{};
  for (int a = 0; a < 3; ++a) g[a] = int32_t(int64_t(in.plus[a]) - int64_t(in.minus[a]));
  return g;
}

Grad3 gradient_cell(const GradCellIn& in, const DatapathConfig& cfg) {
  const int wb = cfg.weight_bits;
  const int64_t one = int64_t(1) << wb;
  const auto& c = in.corners;
  auto at = [&c](int x, int y, int z) { return int64_t(c[x | (y << 1) | (z << 2)]); };
  const int64_t w[3] = {in.w[0], in.w[1], in.w[2]};
  Grad3 g{};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, e = (a + 2) % 3;  // the two other axes
    int64_t sum = 0;                             // Q.2W
    for (int ib = 0; ib < 2; ++ib) {
      for (int ie = 0; ie < 2; ++ie) {
        int idx_hi[3], idx_lo[3];
        idx_hi[a] = 1;
        idx_lo[a] = 0;
        idx_hi[b] = idx_lo[b] = ib;
        idx_hi[e] = idx_lo[e] = ie;
        const int64_t wb_ = ib ? w[b] : one - w[b];
        const int64_t we_ = ie ? w[e] : one - w[e];
        sum +=
            (at(idx_hi[0], idx_hi[1], idx_hi[2]) - at(idx_lo[0], idx_lo[1], idx_lo[2])) * wb_ * we_;
      }
    }
    // 2 * sum / 2^(2W) in Q.VF.
    const int shift = 2 * wb - 1 - cfg.value_frac_bits;
    if (shift > 0) {
      g[a] = int32_t(div_round(sum, int64_t(1) << shift));
    } else {
      g[a] = int32_t(sum * (int64_t(1) << -shift));
    }
  }
  return g;
}

}  // namespace leapcast::dp
