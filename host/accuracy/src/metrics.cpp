#include "leapcast/accuracy/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "leapcast/volume.hpp"

namespace leapcast::accuracy {

ImageError compare(const Image& truth, const Image& test) {
  if (truth.width != test.width || truth.height != test.height) {
    throw InputError("accuracy: image sizes differ (" + std::to_string(truth.width) + "x" +
                     std::to_string(truth.height) + " vs " + std::to_string(test.width) + "x" +
                     std::to_string(test.height) + ")");
  }
  ImageError e;
  e.psnr_db = psnr_rgb(truth, test);
  const size_t n = size_t(truth.width) * size_t(truth.height);
  size_t over = 0;
  for (size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      worst = std::max(worst, std::abs(int(truth.rgba[i * 4 + c]) - int(test.rgba[i * 4 + c])));
    }
    e.max_abs = std::max(e.max_abs, worst);
    if (worst > 1) ++over;
  }
  e.pct_over_1lsb = n ? 100.0 * double(over) / double(n) : 0.0;
  return e;
}

namespace {

void check_sizes(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) {
    throw InputError("accuracy: image sizes differ (" + std::to_string(a.width) + "x" +
                     std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + ")");
  }
}

std::vector<double> luminance(const Image& im) {
  const size_t n = size_t(im.width) * size_t(im.height);
  std::vector<double> y(n);
  for (size_t i = 0; i < n; ++i) {
    y[i] = 0.299 * im.rgba[i * 4] + 0.587 * im.rgba[i * 4 + 1] + 0.114 * im.rgba[i * 4 + 2];
  }
  return y;
}

// Separable Gaussian blur, the kernel cut at 3 sigma and renormalised at the borders (so a
// constant image stays constant up to the edge).
std::vector<double> blur(const std::vector<double>& in, int w, int h, double sigma) {
  const int r = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> k(size_t(2 * r + 1));
  for (int i = -r; i <= r; ++i) k[size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<double> tmp(in.size()), out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0, ws = 0.0;
      for (int i = std::max(-r, -x); i <= std::min(r, w - 1 - x); ++i) {
        s += k[size_t(i + r)] * in[size_t(y) * size_t(w) + size_t(x + i)];
        ws += k[size_t(i + r)];
      }
      tmp[size_t(y) * size_t(w) + size_t(x)] = s / ws;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0, ws = 0.0;
      for (int i = std::max(-r, -y); i <= std::min(r, h - 1 - y); ++i) {
        s += k[size_t(i + r)] * tmp[size_t(y + i) * size_t(w) + size_t(x)];
        ws += k[size_t(i + r)];
      }
      out[size_t(y) * size_t(w) + size_t(x)] = s / ws;
    }
  return out;
}

}  // namespace

double ssim(const Image& truth, const Image& test) {
  check_sizes(truth, test);
  const int w = truth.width, h = truth.height;
  const std::vector<double> a = luminance(truth), b = luminance(test);
  const size_t n = a.size();
  std::vector<double> aa(n), bb(n), ab(n);
  for (size_t i = 0; i < n; ++i) {
    aa[i] = a[i] * a[i];
    bb[i] = b[i] * b[i];
    ab[i] = a[i] * b[i];
  }
  const double sigma = 1.5;
  const auto ma = blur(a, w, h, sigma), mb = blur(b, w, h, sigma);
  const auto saa = blur(aa, w, h, sigma), sbb = blur(bb, w, h, sigma), sab = blur(ab, w, h, sigma);
  const double c1 = (0.01 * 255.0) * (0.01 * 255.0), c2 = (0.03 * 255.0) * (0.03 * 255.0);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double va = saa[i] - ma[i] * ma[i], vb = sbb[i] - mb[i] * mb[i];
    const double cov = sab[i] - ma[i] * mb[i];
    sum += ((2.0 * ma[i] * mb[i] + c1) * (2.0 * cov + c2)) /
           ((ma[i] * ma[i] + mb[i] * mb[i] + c1) * (va + vb + c2));
  }
  return n ? sum / double(n) : 1.0;
}

double ring_rms(const Image& truth, const Image& test) {
  check_sizes(truth, test);
  const std::vector<double> a = luminance(truth), b = luminance(test);
  std::vector<double> d(a.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = b[i] - a[i];
  const auto fine = blur(d, truth.width, truth.height, 1.0);
  const auto coarse = blur(d, truth.width, truth.height, 6.0);
  double sum = 0.0;
  for (size_t i = 0; i < d.size(); ++i) sum += (fine[i] - coarse[i]) * (fine[i] - coarse[i]);
  return d.empty() ? 0.0 : std::sqrt(sum / double(d.size()));
}

Image error_map(const Image& truth, const Image& test, double full_scale) {
  check_sizes(truth, test);
  const std::vector<double> a = luminance(truth), b = luminance(test);
  Image out(truth.width, truth.height);
  for (size_t i = 0; i < a.size(); ++i) {
    const double t = std::clamp(std::fabs(b[i] - a[i]) / full_scale, 0.0, 1.0) * 3.0;
    out.rgba[i * 4] = uint8_t(std::lround(255.0 * std::clamp(t, 0.0, 1.0)));
    out.rgba[i * 4 + 1] = uint8_t(std::lround(255.0 * std::clamp(t - 1.0, 0.0, 1.0)));
    out.rgba[i * 4 + 2] = uint8_t(std::lround(255.0 * std::clamp(t - 2.0, 0.0, 1.0)));
    out.rgba[i * 4 + 3] = 255;
  }
  return out;
}

std::vector<size_t> pareto_front(const std::vector<double>& cost,
                                 const std::vector<double>& error) {
  std::vector<size_t> order(cost.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return cost[a] != cost[b] ? cost[a] < cost[b] : error[a] < error[b];
  });
  std::vector<size_t> front;
  for (size_t i : order) {
    if (front.empty() || error[i] < error[front.back()]) front.push_back(i);
  }
  return front;
}

}  // namespace leapcast::accuracy
