#include "leapcast/imageio/draw.hpp"

#include <SDL.h>
#include <SDL_ttf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>

namespace leapcast::imageio {

namespace {

// One DejaVu Sans face per text scale, opened on first use. SDL_ttf is not thread-safe, so every
// use of it holds this lock; text is drawn on one thread in practice (plots, the HUD).
struct Fonts {
  std::mutex lock;
  std::map<int, TTF_Font*> by_scale;
  bool ready = false;
  // Closed at exit, so that a leak checker sees nothing of SDL_ttf's left behind.
  ~Fonts() {
    for (const auto& entry : by_scale) TTF_CloseFont(entry.second);
    if (ready) TTF_Quit();
  }
};

Fonts& fonts() {
  static Fonts f;
  return f;
}

// The face for `scale`, sized so that a capital is about 7 x scale pixels tall (DejaVu Sans: cap
// height 0.73 em), the height the layouts were drawn for. The caller holds the lock.
TTF_Font* face(int scale) {
  Fonts& f = fonts();
  if (!f.ready) {
    if (TTF_Init() != 0) throw std::runtime_error(std::string("SDL_ttf: ") + TTF_GetError());
    f.ready = true;
  }
  auto it = f.by_scale.find(scale);
  if (it != f.by_scale.end()) return it->second;
  TTF_Font* font = TTF_OpenFont(LEAPCAST_FONT_FILE, int(std::lround(9.6 * scale)));
  if (!font) {
    throw std::runtime_error(std::string("font ") + LEAPCAST_FONT_FILE + ": " + TTF_GetError() +
                             " (install fonts-dejavu-core)");
  }
  TTF_SetFontHinting(font, TTF_HINTING_LIGHT);
  f.by_scale.emplace(scale, font);
  return font;
}

// Rows above the top of a capital in the rendered surface: text is placed by that top, as the
// layouts expect, not by the line's ascent.
int cap_offset(TTF_Font* font) {
  int minx = 0, maxx = 0, miny = 0, maxy = 0, advance = 0;
  if (TTF_GlyphMetrics(font, 'H', &minx, &maxx, &miny, &maxy, &advance) != 0) return 0;
  return std::max(0, TTF_FontAscent(font) - maxy);
}

}  // namespace

int text_width(const std::string& text, int scale) {
  if (text.empty()) return 0;
  std::lock_guard<std::mutex> hold(fonts().lock);
  int w = 0, h = 0;
  if (TTF_SizeUTF8(face(std::max(1, scale)), text.c_str(), &w, &h) != 0) return 0;
  return w;
}

void draw_text(Image& img, int x, int y, const std::string& text, Rgb c, int scale) {
  if (text.empty()) return;
  std::lock_guard<std::mutex> hold(fonts().lock);
  TTF_Font* font = face(std::max(1, scale));
  SDL_Surface* raw = TTF_RenderUTF8_Blended(font, text.c_str(), SDL_Color{255, 255, 255, 255});
  if (!raw) throw std::runtime_error(std::string("SDL_ttf: ") + TTF_GetError());
  // In a known pixel format, so that the coverage is one byte at a known place.
  SDL_Surface* s = SDL_ConvertSurfaceFormat(raw, SDL_PIXELFORMAT_RGBA32, 0);
  SDL_FreeSurface(raw);
  if (!s) throw std::runtime_error(std::string("SDL: ") + SDL_GetError());
  const int top = cap_offset(font);
  for (int v = top; v < s->h; ++v) {
    const auto* row = static_cast<const uint8_t*>(s->pixels) + size_t(v) * size_t(s->pitch);
    for (int u = 0; u < s->w; ++u) {
      const int a = row[4 * u + 3];
      if (a == 0) continue;
      const int px = x + u, py = y + (v - top);
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      uint8_t* p = img.pixel(px, py);
      for (int k = 0; k < 3; ++k) p[k] = uint8_t((p[k] * (255 - a) + c[size_t(k)] * a + 127) / 255);
      p[3] = 255;
    }
  }
  SDL_FreeSurface(s);
}

}  // namespace leapcast::imageio
