#include "leapcast/prep/prefilter.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "phantom_detail.hpp"

namespace leapcast::prep {

namespace {

std::vector<float> kernel(double sigma_vox) {
  const int r = std::max(1, int(std::ceil(3.0 * sigma_vox)));
  std::vector<float> k(size_t(2 * r + 1));
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += std::exp(-0.5 * i * i / (sigma_vox * sigma_vox));
  for (int i = -r; i <= r; ++i)
    k[size_t(i + r)] = float(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox)) / sum);
  return k;
}

// One pass along axis `a` of the float grid.
void pass(std::vector<float>& g, glm::ivec3 dims, int a, const std::vector<float>& k) {
  const int r = int(k.size() / 2);
  const int n = dims[a];
  const size_t stride = a == 0 ? 1 : a == 1 ? size_t(dims.x) : size_t(dims.x) * size_t(dims.y);
  // Lines along a: indexed by the other two coordinates.
  const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
  const size_t lines = size_t(dims[u]) * size_t(dims[v]);
  const size_t su = u == 0 ? 1 : size_t(dims.x);
  const size_t sv = v == 1 ? size_t(dims.x) : size_t(dims.x) * size_t(dims.y);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, lines, 64),
                    [&](const tbb::blocked_range<size_t>& rg) {
                      std::vector<float> line(static_cast<size_t>(n));
                      for (size_t l = rg.begin(); l != rg.end(); ++l) {
                        const size_t base = (l % size_t(dims[u])) * su + (l / size_t(dims[u])) * sv;
                        for (int i = 0; i < n; ++i) line[size_t(i)] = g[base + size_t(i) * stride];
                        for (int i = 0; i < n; ++i) {
                          float s = 0.0f;
                          for (int j = -r; j <= r; ++j)
                            s += k[size_t(j + r)] * line[size_t(std::clamp(i + j, 0, n - 1))];
                          g[base + size_t(i) * stride] = s;
                        }
                      }
                    });
}

}  // namespace

Volume prefilter_volume(const Volume& volume, double sigma_mm, int threads) {
  if (!(sigma_mm >= 0.0 && sigma_mm <= 5.0)) {
    throw InputError("prefilter: sigma must be in [0, 5] mm, got " + std::to_string(sigma_mm));
  }
  volume.validate("prefilter volume");
  Volume out = volume;
  if (sigma_mm == 0.0) return out;
  detail::run_with_threads(threads, [&] {
    std::vector<float> g(volume.hu.begin(), volume.hu.end());
    for (int a = 0; a < 3; ++a) {
      if (volume.dims[a] > 1) pass(g, volume.dims, a, kernel(sigma_mm / volume.spacing_mm[a]));
    }
    detail::store_hu(g, out.hu);
  });
  return out;
}

}  // namespace leapcast::prep
