#include "leapcast/accuracy/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace leapcast::accuracy {

namespace {

// 3x5 glyphs, one row per 3 bits (MSB left): digits, '.', '-', 'e'.
int glyph_row(char c, int row) {
  static const char* digits[10] = {"75557", "26227", "71747", "71717", "55711",
                                   "74717", "74757", "71111", "75757", "75717"};
  if (c >= '0' && c <= '9') return digits[c - '0'][row] - '0';
  if (c == '.') return row == 4 ? 2 : 0;
  if (c == '-') return row == 2 ? 7 : 0;
  return 0;
}

struct Canvas {
  Image img;
  void put(int x, int y, std::array<uint8_t, 3> c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    uint8_t* p = img.pixel(x, y);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
    p[3] = 255;
  }
  void line(int x0, int y0, int x1, int y1, std::array<uint8_t, 3> c) {
    const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
    for (int i = 0; i <= n; ++i) {
      const double t = n ? double(i) / n : 0.0;
      put(int(std::lround(x0 + t * (x1 - x0))), int(std::lround(y0 + t * (y1 - y0))), c);
    }
  }
  void text(int x, int y, const std::string& s, std::array<uint8_t, 3> c, int scale = 2) {
    for (char ch : s) {
      for (int r = 0; r < 5; ++r) {
        const int bits = glyph_row(ch, r);
        for (int b = 0; b < 3; ++b) {
          if (!(bits & (4 >> b))) continue;
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx) put(x + b * scale + dx, y + r * scale + dy, c);
        }
      }
      x += 4 * scale;
    }
  }
};

std::string number(double v) {
  char buf[32];
  if (std::fabs(v) >= 100 || v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.2g", v);
  }
  return buf;
}

}  // namespace

std::array<uint8_t, 3> series_colour(int series) {
  static const std::array<uint8_t, 3> palette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return palette[((series % 10) + 10) % 10];
}

Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec) {
  Canvas cv{Image(spec.width, spec.height)};
  for (size_t i = 0; i < cv.img.rgba.size(); ++i) cv.img.rgba[i] = 255;
  const int left = 70, right = 20, top = 20, bottom = 50;
  const int pw = spec.width - left - right, ph = spec.height - top - bottom;
  const auto fx = [&](double x) { return spec.log_x ? std::log10(std::max(x, 1e-12)) : x; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotPoint& p : points) {
    x0 = std::min(x0, fx(p.x));
    x1 = std::max(x1, fx(p.x));
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  if (points.empty()) x0 = y0 = 0, x1 = y1 = 1;
  if (spec.log_x) {
    x0 = std::floor(x0);
    x1 = std::max(std::ceil(x1), x0 + 1);
  } else if (x1 <= x0) {
    x1 = x0 + 1;
  }
  if (spec.y_max > spec.y_min) {
    y0 = spec.y_min;
    y1 = spec.y_max;
  } else {
    y0 = std::floor(y0 / 10) * 10;
    y1 = std::max(std::ceil(y1 / 10) * 10, y0 + 10);
  }
  const auto sx = [&](double x) { return left + int(std::lround((fx(x) - x0) / (x1 - x0) * pw)); };
  const auto sy = [&](double y) {
    return top + ph - int(std::lround((std::clamp(y, y0, y1) - y0) / (y1 - y0) * ph));
  };
  const std::array<uint8_t, 3> black{0, 0, 0}, grey{200, 200, 200};
  for (double m : spec.y_marks) {
    if (m > y0 && m < y1) cv.line(left, sy(m), left + pw, sy(m), grey);
  }
  cv.line(left, top + ph, left + pw, top + ph, black);
  cv.line(left, top, left, top + ph, black);
  if (spec.log_x) {
    for (int d = int(x0); d <= int(x1); ++d) {
      const int x = left + int(std::lround((d - x0) / (x1 - x0) * pw));
      cv.line(x, top + ph, x, top + ph + 6, black);
      cv.text(x - 10, top + ph + 12, number(std::pow(10.0, d)), black);
      for (int k = 2; k < 10 && d < int(x1); ++k) {
        const int xm = left + int(std::lround((d + std::log10(k) - x0) / (x1 - x0) * pw));
        cv.line(xm, top + ph, xm, top + ph + 3, black);
      }
    }
  } else {
    for (int k = 0; k <= 5; ++k) {
      const double v = x0 + (x1 - x0) * k / 5;
      const int x = left + pw * k / 5;
      cv.line(x, top + ph, x, top + ph + 6, black);
      cv.text(x - 10, top + ph + 12, number(v), black);
    }
  }
  for (int k = 0; k <= 5; ++k) {
    const double v = y0 + (y1 - y0) * k / 5;
    const int y = sy(v);
    cv.line(left - 6, y, left, y, black);
    cv.text(8, y - 5, number(v), black);
  }
  for (size_t i = 1; i < spec.line.size(); ++i) {
    cv.line(sx(spec.line[i - 1].x), sy(spec.line[i - 1].y), sx(spec.line[i].x), sy(spec.line[i].y),
            black);
  }
  for (const PlotPoint& p : points) {
    const int cx = sx(p.x), cy = sy(p.y);
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx) cv.put(cx + dx, cy + dy, series_colour(p.series));
  }
  return cv.img;
}

}  // namespace leapcast::accuracy
