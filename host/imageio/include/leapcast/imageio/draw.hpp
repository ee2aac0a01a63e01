// Drawing into an 8-bit RGBA Image: the text (DejaVu Sans through SDL_ttf) and the lines that the
// viewer's HUD, the accuracy plots and the design-space plots share.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "leapcast/image.hpp"

namespace leapcast::imageio {

using Rgb = std::array<uint8_t, 3>;

// Sets one pixel opaque; positions outside the image are ignored, so callers may clip loosely.
void put_pixel(Image& img, int x, int y, Rgb c);

// A straight line from (x0, y0) to (x1, y1), `width` pixels thick (grown right and down).
void draw_line(Image& img, int x0, int y0, int x1, int y1, Rgb c, int width = 1);

// UTF-8 text in DejaVu Sans (fonts-dejavu-core), anti-aliased over what is there, with the top
// of its capitals at y and its left edge at x; `scale` sizes it so that a capital is about
// 7 x scale pixels tall. vertical: rotated a quarter turn anticlockwise, reading bottom to top
// from (x, y). Throws std::runtime_error if the font cannot be opened.
void draw_text(Image& img, int x, int y, const std::string& text, Rgb c, int scale = 1,
               bool vertical = false);
// The advance of `text` in pixels at `scale`.
int text_width(const std::string& text, int scale = 1);
// A capital's height at scale 1, the unit the layouts space lines by.
inline constexpr int kGlyphHeight = 7;

}  // namespace leapcast::imageio
