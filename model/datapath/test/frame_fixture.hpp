// What the hand-built frames of the datapath tests and the SystemC model tests share, so the two
// program the datapath the same way: an exact distance field and the registers every such frame
// sets alike. Header-only; tests only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "leapcast/dp/datapath.hpp"

namespace leapcast::dp::test {

// Ds of a unit-spacing volume in the device's Q.6 mm: for each voxel the distance to the nearest
// non-zero voxel, by brute force (0 on and inside the wall).
inline std::vector<uint16_t> brute_force_ds(const std::vector<uint16_t>& v, const Vec3i32& dims) {
  const int n = dims[0] * dims[1] * dims[2];
  std::vector<uint16_t> d(v.size());
  auto idx = [&](int x, int y, int z) { return size_t((z * dims[1] + y) * dims[0] + x); };
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x) {
        double best = v[idx(x, y, z)] != 0 ? 0.0 : 1e9;
        for (int c = 0; c < n && best > 0; ++c) {
          if (v[size_t(c)] == 0) continue;
          const int cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
          best = std::min(best, std::sqrt(double((cx - x) * (cx - x) + (cy - y) * (cy - y) +
                                                 (cz - z) * (cz - z))));
        }
        d[idx(x, y, z)] = uint16_t(std::min(65535.0, std::floor(best * 64.0)));
      }
  return d;
}

// The registers of a frame at unit spacing that depend only on the step: the step per axis, the
// unit gradient scale, the lossless leap margin (1.5 |h| plus the rounding allowance), 1/step,
// early termination at 0.95 and the default Lighting's coefficients.
inline void set_step_registers(FrameRegs& g, double step) {
  for (int a = 0; a < 3; ++a) {
    g.step_idx[a] = uint32_t(std::lround(step * (1 << 24)));
    g.grad_scale[a] = 65536;
  }
  const double allowance = std::sqrt(3.0) * std::ldexp(1.0, -16) + std::ldexp(1.0, -10);
  g.margin = uint32_t(std::ceil((1.5 * std::sqrt(3.0) + allowance) * 64));
  g.inv_step =
      uint32_t(std::floor(65536.0 / (step * (1 + std::ldexp(1.0, -20)) + std::ldexp(1.0, -22))));
  g.ert_threshold = uint32_t(std::ceil(0.95 * 65536));
  g.ka = 614;
  g.kd = 3072;
  g.ks = 1024;
}

}  // namespace leapcast::dp::test
