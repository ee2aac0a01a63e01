#include "leapcast/accuracy/metrics.hpp"

#include <algorithm>
#include <cstdlib>
#include <numeric>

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
