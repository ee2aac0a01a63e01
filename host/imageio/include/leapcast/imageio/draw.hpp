// Text on an 8-bit RGBA Image in DejaVu Sans through SDL_ttf: the viewer's HUD. (Plots are drawn
// by PLplot, leapcast/accuracy/plot.hpp.)
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "leapcast/image.hpp"

namespace leapcast::imageio {

using Rgb = std::array<uint8_t, 3>;

// UTF-8 text in DejaVu Sans (fonts-dejavu-core), anti-aliased over what is there, with the top
// of its capitals at y and its left edge at x; `scale` sizes it so that a capital is about
// 7 x scale pixels tall. Throws std::runtime_error if the font cannot be opened.
void draw_text(Image& img, int x, int y, const std::string& text, Rgb c, int scale = 1);
// The advance of `text` in pixels at `scale`.
int text_width(const std::string& text, int scale = 1);
// A capital's height at scale 1, the unit the layouts space lines by.
inline constexpr int kGlyphHeight = 7;

}  // namespace leapcast::imageio
