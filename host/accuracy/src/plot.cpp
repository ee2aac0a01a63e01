#include "leapcast/accuracy/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "leapcast/imageio/draw.hpp"

namespace leapcast::accuracy {

namespace {

using Rgb = imageio::Rgb;

// Whether (dx, dy) is inside a marker: radius 3 (7x7 box), 4 for the shapes that look smaller
// than a square.
bool in_marker(int shape, int dx, int dy) {
  const int ax = std::abs(dx), ay = std::abs(dy);
  switch (shape) {
    case 1:
      return dx * dx + dy * dy <= 17;  // circle
    case 2:
      return dy >= -4 && dy <= 3 && 2 * ax <= dy + 4;  // triangle up
    case 3:
      return ax + ay <= 4;  // diamond
    case 4:
      return dy <= 4 && dy >= -3 && 2 * ax <= 4 - dy;  // triangle down
    case 5:
      return (ax <= 1 && ay <= 4) || (ay <= 1 && ax <= 4);  // plus
    case 6:
      return std::abs(ax - ay) <= 1 && ax <= 4;  // cross
    default:
      return ax <= 3 && ay <= 3;  // square
  }
}

// With an outline, the pixels around the shape (8-neighbours not in it) are drawn black.
void marker(Image& img, int cx, int cy, int shape, Rgb c, bool outline = false) {
  for (int dy = -5; dy <= 5; ++dy)
    for (int dx = -5; dx <= 5; ++dx) {
      if (in_marker(shape, dx, dy)) {
        imageio::put_pixel(img, cx + dx, cy + dy, c);
      } else if (outline) {
        bool near = false;
        for (int ey = -1; ey <= 1 && !near; ++ey)
          for (int ex = -1; ex <= 1 && !near; ++ex) near = in_marker(shape, dx + ex, dy + ey);
        if (near) imageio::put_pixel(img, cx + dx, cy + dy, {0, 0, 0});
      }
    }
}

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

int plot_text_width(const std::string& text, int scale) {
  return imageio::text_width(text, scale);
}

void draw_plot_text(Image& img, int x, int y, const std::string& text, Rgb colour, int scale,
                    bool vertical) {
  imageio::draw_text(img, x, y, text, colour, scale, vertical);
}

std::array<uint8_t, 3> series_colour(int series) {
  static const std::array<uint8_t, 3> palette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return palette[((series % 10) + 10) % 10];
}

int series_marker(int series) {
  const int s = std::max(series, 0);
  return (s + s / 10) % 7;
}

Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec) {
  Image img(spec.width, spec.height);
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = 255;
  const Rgb black{0, 0, 0}, grey{200, 200, 200}, dark{110, 110, 110};
  constexpr int kScale = 2, kGlyphH = 7 * kScale;
  std::vector<int> named;
  size_t longest =
      std::max(spec.line.empty() ? 0 : spec.line_label.size(), spec.outline_label.size());
  for (size_t i = 0; i < spec.legend.size(); ++i) {
    if (spec.legend[i].empty()) continue;
    named.push_back(int(i));
    longest = std::max(longest, spec.legend[i].size());
  }
  const bool has_legend = !named.empty() || !spec.outline_label.empty();
  const bool annotated =
      has_legend || !spec.title.empty() || !spec.x_label.empty() || !spec.y_label.empty();
  const int legend_w = has_legend ? 40 + plot_text_width(std::string(longest, 'x'), kScale) : 0;
  const int left = 70 + (spec.y_label.empty() ? 0 : kGlyphH + 10);
  const int right = 20 + legend_w + (annotated && !spec.y_marks.empty() ? 76 : 0);
  const int top = 20 + (spec.title.empty() ? 0 : kGlyphH + 14);
  const int bottom = 50 + (spec.x_label.empty() ? 0 : kGlyphH + 12);
  const int pw = std::max(spec.width - left - right, 10),
            ph = std::max(spec.height - top - bottom, 10);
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
  for (double m : spec.y_marks) {
    if (!(m > y0 && m < y1)) continue;
    imageio::draw_line(img, left, sy(m), left + pw, sy(m), grey);
    if (annotated) {
      draw_plot_text(img, left + pw + 6, sy(m) - kGlyphH / 2, number(m) + " dB", dark, kScale);
    }
  }
  imageio::draw_line(img, left, top + ph, left + pw, top + ph, black);
  imageio::draw_line(img, left, top, left, top + ph, black);
  const auto tick_label = [&](int x, double v) {
    const std::string s = number(v);
    draw_plot_text(img, x - plot_text_width(s, kScale) / 2, top + ph + 12, s, black, kScale);
  };
  if (spec.log_x) {
    for (int d = int(x0); d <= int(x1); ++d) {
      const int x = left + int(std::lround((d - x0) / (x1 - x0) * pw));
      imageio::draw_line(img, x, top + ph, x, top + ph + 6, black);
      tick_label(x, std::pow(10.0, d));
      for (int k = 2; k < 10 && d < int(x1); ++k) {
        const int xm = left + int(std::lround((d + std::log10(k) - x0) / (x1 - x0) * pw));
        imageio::draw_line(img, xm, top + ph, xm, top + ph + 3, black);
      }
    }
  } else {
    for (int k = 0; k <= 5; ++k) {
      const int x = left + pw * k / 5;
      imageio::draw_line(img, x, top + ph, x, top + ph + 6, black);
      tick_label(x, x0 + (x1 - x0) * k / 5);
    }
  }
  for (int k = 0; k <= 5; ++k) {
    const double v = y0 + (y1 - y0) * k / 5;
    const int y = sy(v);
    imageio::draw_line(img, left - 6, y, left, y, black);
    const std::string s = number(v);
    draw_plot_text(img, left - 10 - plot_text_width(s, kScale), y - kGlyphH / 2, s, black, kScale);
  }
  if (!spec.title.empty()) {
    draw_plot_text(img, std::max(4, left + (pw - plot_text_width(spec.title, kScale)) / 2), 14,
                   spec.title, black, kScale);
  }
  if (!spec.x_label.empty()) {
    draw_plot_text(img, left + (pw - plot_text_width(spec.x_label, kScale)) / 2,
                   top + ph + 12 + kGlyphH + 12, spec.x_label, black, kScale);
  }
  if (!spec.y_label.empty()) {
    draw_plot_text(img, 8, top + (ph + plot_text_width(spec.y_label, kScale)) / 2, spec.y_label,
                   black, kScale, true);
  }
  for (size_t i = 1; i < spec.line.size(); ++i) {
    imageio::draw_line(img, sx(spec.line[i - 1].x), sy(spec.line[i - 1].y), sx(spec.line[i].x),
                       sy(spec.line[i].y), black, 2);
  }
  for (const PlotPoint& p : points) {
    const int shape = spec.marker_shapes ? series_marker(p.series) : 0;
    marker(img, sx(p.x), sy(p.y), shape, series_colour(p.series), p.outline);
  }
  if (has_legend) {
    const int lx = spec.width - 10 - legend_w, row = kGlyphH + 8;
    int ly = top;
    for (int s : named) {
      const int shape = spec.marker_shapes ? series_marker(s) : 0;
      marker(img, lx + 10, ly + kGlyphH / 2, shape, series_colour(s));
      draw_plot_text(img, lx + 26, ly, spec.legend[size_t(s)], black, kScale);
      ly += row;
    }
    if (!spec.outline_label.empty()) {
      marker(img, lx + 10, ly + kGlyphH / 2, 0, {190, 190, 190}, true);
      draw_plot_text(img, lx + 26, ly, spec.outline_label, black, kScale);
      ly += row;
    }
    if (!spec.line.empty()) {
      imageio::draw_line(img, lx + 2, ly + kGlyphH / 2, lx + 18, ly + kGlyphH / 2, black, 2);
      draw_plot_text(img, lx + 26, ly, spec.line_label, black, kScale);
    }
  }
  return img;
}

}  // namespace leapcast::accuracy
