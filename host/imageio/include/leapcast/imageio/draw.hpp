// Drawing into an 8-bit RGBA Image without a graphics library: the 5x7 text and the lines that the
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

// Text in a 5x7 bitmap font (upper case, digits and common punctuation; lower case is drawn as
// upper case, other characters as blanks) with its top-left corner at (x, y), each font pixel
// scale x scale. vertical: rotated a quarter turn anticlockwise, reading bottom to top from (x, y).
void draw_text(Image& img, int x, int y, const std::string& text, Rgb c, int scale = 1,
               bool vertical = false);
// Advance of `text`: 6 font pixels per character (5 plus a gap).
int text_width(const std::string& text, int scale = 1);
inline constexpr int kGlyphHeight = 7;

}  // namespace leapcast::imageio
