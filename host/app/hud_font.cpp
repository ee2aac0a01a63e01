#include "hud_font.hpp"

#include "leapcast/imageio/draw.hpp"

namespace leapcast::app {
namespace {

void blend(Image& img, int x, int y, uint32_t rgb, int a) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  uint8_t* p = img.pixel(x, y);
  const uint8_t c[3] = {uint8_t(rgb >> 16), uint8_t(rgb >> 8), uint8_t(rgb)};
  for (int k = 0; k < 3; ++k) p[k] = uint8_t((p[k] * (255 - a) + c[k] * a) / 255);
  p[3] = 255;
}

}  // namespace

int text_width(const std::string& text, int scale) {
  return imageio::text_width(text, scale);
}

void draw_text(Image& img, int x, int y, const std::string& text, int scale, uint32_t rgb) {
  // The dark box keeps the HUD legible over a bright wall.
  for (int yy = y - scale; yy < y + 9 * scale; ++yy)
    for (int xx = x - scale; xx < x + text_width(text, scale); ++xx) blend(img, xx, yy, 0, 150);
  imageio::draw_text(img, x, y, text, {uint8_t(rgb >> 16), uint8_t(rgb >> 8), uint8_t(rgb)}, scale);
}

}  // namespace leapcast::app
