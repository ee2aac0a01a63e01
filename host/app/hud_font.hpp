// A 5x7 bitmap font for the viewer's HUD (SDL2 draws no text). Upper case, digits and the
// punctuation the HUD uses; lower case is drawn as upper case, anything else as a blank.
#pragma once

#include <cstdint>
#include <string>

#include "leapcast/image.hpp"

namespace leapcast::app {

// Draws text with its top-left corner at (x, y), each font pixel scale x scale, over a dark box.
void draw_text(Image& img, int x, int y, const std::string& text, int scale = 2,
               uint32_t rgb = 0xffffff);
int text_width(const std::string& text, int scale = 2);

}  // namespace leapcast::app
