// The viewer's HUD text: imageio's DejaVu Sans (SDL_ttf) over a dark box, so that it stays
// legible over a bright wall.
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
