// The frame buffer every backend returns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace leapcast {

// 8-bit RGBA, row 0 at the top, premultiplied by coverage (the background is black, alpha 0).
// The largest image side the float backend and the scene file take (the fixed-point backends
// have the device's own limit, hw::kMaxImageDim).
inline constexpr int kMaxImageSide = 8192;

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4, 0) {}
  uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const uint8_t* pixel(int x, int y) const {
    return &rgba[(static_cast<size_t>(y) * width + x) * 4];
  }
};

// PSNR in dB over the RGB channels (inf when identical).
double psnr_rgb(const Image& a, const Image& b);

}  // namespace leapcast
