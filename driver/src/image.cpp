#include "leapcast/image.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace leapcast {

double psnr_rgb(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) {
    throw std::invalid_argument("psnr_rgb: image sizes differ");
  }
  double sse = 0.0;
  const size_t n = static_cast<size_t>(a.width) * a.height;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i * 4 + c]) - double(b.rgba[i * 4 + c]);
      sse += d * d;
    }
  }
  if (sse == 0.0) return std::numeric_limits<double>::infinity();
  const double mse = sse / double(n * 3);
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace leapcast
