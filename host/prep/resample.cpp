#include "leapcast/prep/resample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "leapcast/io/memory_budget.hpp"
#include "phantom_detail.hpp"

namespace leapcast::prep {

namespace {

// Where an output sample along an axis reads its input: the first of four input indices
// (clamped per tap) and the Catmull-Rom weights.
struct Tap {
  int i0;
  std::array<float, 4> w;
};

std::vector<Tap> taps(int n_in, int n_out) {
  std::vector<Tap> out(static_cast<size_t>(n_out));
  const double scale = n_out > 1 ? double(n_in - 1) / double(n_out - 1) : 0.0;
  for (int j = 0; j < n_out; ++j) {
    const double x = j * scale;
    const int i = std::min(int(std::floor(x)), n_in - 1);
    const double t = x - i, t2 = t * t, t3 = t2 * t;
    out[size_t(j)] = {i - 1,
                      {float(0.5 * (-t3 + 2.0 * t2 - t)), float(0.5 * (3.0 * t3 - 5.0 * t2 + 2.0)),
                       float(0.5 * (-3.0 * t3 + 4.0 * t2 + t)), float(0.5 * (t3 - t2))}};
  }
  return out;
}

size_t count(glm::ivec3 d) {
  return size_t(d.x) * size_t(d.y) * size_t(d.z);
}

// One pass along axis a from grid `in` (dims d) to a grid whose axis a has n samples.
std::vector<float> pass(const std::vector<float>& in, glm::ivec3 d, int a, int n) {
  glm::ivec3 e = d;
  e[a] = n;
  std::vector<float> out(count(e));
  const std::vector<Tap> tp = taps(d[a], n);
  const auto stride = [](glm::ivec3 g, int axis) {
    return axis == 0 ? size_t(1) : axis == 1 ? size_t(g.x) : size_t(g.x) * size_t(g.y);
  };
  const size_t si = stride(d, a), so = stride(e, a);
  // Lines along a, indexed by the other two coordinates.
  const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
  const size_t lines = size_t(d[u]) * size_t(d[v]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, lines, 64),
                    [&](const tbb::blocked_range<size_t>& rg) {
                      for (size_t l = rg.begin(); l != rg.end(); ++l) {
                        const size_t cu = l % size_t(d[u]), cv = l / size_t(d[u]);
                        const size_t bi = cu * stride(d, u) + cv * stride(d, v);
                        const size_t bo = cu * stride(e, u) + cv * stride(e, v);
                        for (int j = 0; j < n; ++j) {
                          const Tap& t = tp[size_t(j)];
                          float s = 0.0f;
                          for (int k = 0; k < 4; ++k) {
                            const int i = std::clamp(t.i0 + k, 0, d[a] - 1);
                            s += t.w[size_t(k)] * in[bi + size_t(i) * si];
                          }
                          out[bo + size_t(j) * so] = s;
                        }
                      }
                    });
  return out;
}

}  // namespace

glm::ivec3 resampled_dims(const Volume& volume, double spacing_mm) {
  glm::ivec3 d = volume.dims;
  if (spacing_mm <= 0.0) return d;
  for (int a = 0; a < 3; ++a) {
    if (volume.spacing_mm[a] > spacing_mm * (1.0 + 1e-9) && d[a] > 1) {
      const double extent = (d[a] - 1) * volume.spacing_mm[a];
      d[a] = int(std::ceil(extent / spacing_mm - 1e-9)) + 1;
    }
  }
  return d;
}

Volume resample_volume(const Volume& volume, double spacing_mm, int threads) {
  if (!(spacing_mm == 0.0 || (spacing_mm >= 0.1 && spacing_mm <= 5.0))) {
    throw InputError("resample: spacing must be 0 (off) or in [0.1, 5] mm, got " +
                     std::to_string(spacing_mm));
  }
  volume.validate("resample volume");
  const glm::ivec3 to = resampled_dims(volume, spacing_mm);
  if (to == volume.dims) return volume;
  // The int16 result plus the two float grids of the passes.
  io::check_memory(io::grid_bytes(to, 2.0 + 8.0), "resample to " + std::to_string(to.x) + "x" +
                                                      std::to_string(to.y) + "x" +
                                                      std::to_string(to.z));
  Volume out;
  out.dims = to;
  out.origin_mm = volume.origin_mm;
  for (int a = 0; a < 3; ++a) {
    out.spacing_mm[a] = to[a] == volume.dims[a]
                            ? volume.spacing_mm[a]
                            : (volume.dims[a] - 1) * volume.spacing_mm[a] / (to[a] - 1);
  }
  detail::run_with_threads(threads, [&] {
    std::vector<float> g(volume.hu.begin(), volume.hu.end());
    glm::ivec3 d = volume.dims;
    for (int a = 0; a < 3; ++a) {
      if (to[a] == d[a]) continue;
      g = pass(g, d, a, to[a]);
      d[a] = to[a];
    }
    detail::store_hu(g, out.hu);
  });
  return out;
}

}  // namespace leapcast::prep
