#include "leapcast/accuracy/plot.hpp"

#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

namespace leapcast::accuracy {

namespace {

// Text height and marker size in pixels (PLplot's character height, its symbol height).
constexpr double kTextPx = 12.5, kMarkerPx = 12.0;
// The colour-map entry every pen colour is loaded into (0 is the background).
constexpr int kPen = 1;

std::string number(double v) {
  char buf[32];
  if (std::fabs(v) >= 100 || v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.2g", v);
  }
  return buf;
}

// The axis ranges of a scatter plot: decades on a log x axis, tens on y unless the spec fixes it.
struct Ranges {
  double x0, x1, y0, y1;
};

Ranges ranges(const std::vector<PlotPoint>& points, const PlotSpec& spec) {
  const auto fx = [&](double x) { return spec.log_x ? std::log10(std::max(x, 1e-12)) : x; };
  Ranges r{1e300, -1e300, 1e300, -1e300};
  for (const PlotPoint& p : points) {
    r.x0 = std::min(r.x0, fx(p.x));
    r.x1 = std::max(r.x1, fx(p.x));
    r.y0 = std::min(r.y0, p.y);
    r.y1 = std::max(r.y1, p.y);
  }
  if (points.empty()) r = {0, 1, 0, 1};
  // A margin around the data, so that no marker sits on the frame: 5 % of the span (a tenth of a
  // decade at least on a log axis), and a log axis spans a decade at least.
  const double xm = std::max(0.05 * (r.x1 - r.x0), spec.log_x ? 0.1 : 0.0);
  r.x0 -= xm;
  r.x1 += xm;
  if (spec.log_x && r.x1 - r.x0 < 1.0) {
    const double c = 0.5 * (r.x0 + r.x1);
    r.x0 = c - 0.5;
    r.x1 = c + 0.5;
  }
  if (r.x1 <= r.x0) r.x0 -= 0.5, r.x1 += 0.5;
  if (spec.x_max > spec.x_min) {
    r.x0 = fx(spec.x_min);
    r.x1 = fx(spec.x_max);
  }
  if (spec.y_max > spec.y_min) {
    r.y0 = spec.y_min;
    r.y1 = spec.y_max;
  } else {
    const double span = r.y1 - r.y0;
    const double ym = span > 0 ? 0.06 * span : std::max(1.0, 0.1 * std::fabs(r.y1));
    r.y0 -= ym;
    r.y1 += ym;
  }
  return r;
}

// One legend row: a marker (shape, colour, outline) or, with line set, a line sample.
struct LegendRow {
  std::string text;
  int shape = 0;
  Rgb colour{0, 0, 0};
  bool outline = false;
  bool line = false;
};

std::vector<LegendRow> legend_rows(const PlotSpec& spec) {
  std::vector<LegendRow> rows;
  for (size_t i = 0; i < spec.legend.size(); ++i) {
    if (spec.legend[i].empty()) continue;
    const int s = int(i);
    rows.push_back({spec.legend[i], spec.marker_shapes ? series_marker(s) : 0, series_colour(s),
                    false, false});
  }
  if (!spec.outline_label.empty())
    rows.push_back({spec.outline_label, 0, {190, 190, 190}, true, false});
  if (!rows.empty() && !spec.line.empty())
    rows.push_back({spec.line_label, 0, {0, 0, 0}, false, true});
  return rows;
}

// The legend in the box (x0, x1, y0, y1) of normalised page coordinates, rows from the top.
void draw_legend(PlotPage& page, const std::vector<LegendRow>& rows, double x0, double x1,
                 double y0, double y1, double row_h) {
  plstream& p = page.pls();
  p.vpor(x0, x1, y0, y1);
  p.wind(0, 1, 0, 1);
  const double row = row_h / (y1 - y0);
  const double mark_w = 0.09;
  for (size_t i = 0; i < rows.size(); ++i) {
    const double y = 1.0 - (double(i) + 0.5) * row;
    if (rows[i].line) {
      page.colour(rows[i].colour);
      p.width(2.0);
      const PLFLT lx[2] = {0.0, 2 * mark_w}, ly[2] = {y, y};
      p.line(2, lx, ly);
      p.width(1.0);
    } else {
      page.markers({mark_w}, {y}, rows[i].shape, rows[i].colour, rows[i].outline);
    }
    page.colour({0, 0, 0});
    p.ptex(2 * mark_w + 0.05, y, 1, 0, 0, rows[i].text.c_str());
  }
}

}  // namespace

Rgb series_colour(int series) {
  static const Rgb palette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                {188, 189, 34},  {23, 190, 207}};
  return palette[((series % 10) + 10) % 10];
}

int series_marker(int series) {
  const int s = std::max(series, 0);
  return (s + s / 10) % 7;
}

const char* marker_glyph(int shape) {
  static const char* const glyphs[] = {"■", "●", "▲", "◆", "▼", "✚", "✖"};
  return glyphs[std::clamp(shape, 0, 6)];
}

PlotPage::PlotPage(int width, int height) : img_(width, height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw std::invalid_argument("plot: page size must be 16 to 8192 pixels a side");
  }
  std::fill(img_.rgba.begin(), img_.rgba.end(), uint8_t(255));
  pls_ = std::make_unique<plstream>();
  pls_->sdev("memcairo");
  // memcairo draws over the RGBA buffer it is given, so the page starts as the white image.
  pls_->smema(width, height, img_.rgba.data());
  pls_->scolbg(255, 255, 255);
  pls_->init();
  pls_->adv(0);
  PLFLT x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  pls_->gspa(x0, x1, y0, y1);
  width_mm_ = x1 - x0;
  height_mm_ = y1 - y0;
  if (!(width_mm_ > 0 && height_mm_ > 0)) {
    throw std::runtime_error("plot: PLplot's memcairo device did not start (plplot-driver-cairo)");
  }
  // Sizes in pixels whatever the page size (PLplot's defaults scale with the page).
  px_per_mm_ = double(width) / width_mm_;
  pls_->schr(kTextPx / px_per_mm_, 1.0);
  // Tick labels in plain digits: no "(x10^4)" factor beside the axis.
  pls_->sxax(9, 0);
  pls_->syax(9, 0);
  colour({0, 0, 0});
}

PlotPage::~PlotPage() = default;

void PlotPage::colour(Rgb c) {
  pls_->scol0(kPen, c[0], c[1], c[2]);
  pls_->col0(kPen);
}

void PlotPage::markers(const std::vector<double>& x, const std::vector<double>& y, int shape, Rgb c,
                       bool outline, double scale) {
  if (x.empty()) return;
  // plstring draws the glyphs at the text height.
  if (outline) {
    colour({0, 0, 0});
    pls_->schr(kMarkerPx * scale * 1.4 / px_per_mm_, 1.0);
    pls_->string(PLINT(x.size()), x.data(), y.data(), marker_glyph(shape));
  }
  colour(c);
  pls_->schr(kMarkerPx * scale / px_per_mm_, 1.0);
  pls_->string(PLINT(x.size()), x.data(), y.data(), marker_glyph(shape));
  pls_->schr(kTextPx / px_per_mm_, 1.0);
}

Image PlotPage::finish() {
  pls_.reset();  // ends the page: memcairo copies it into the buffer
  return std::move(img_);
}

Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec) {
  PlotPage page(spec.width, spec.height);
  plstream& p = page.pls();
  PLFLT def = 0, ch = 0;
  p.gchr(def, ch);  // text height in mm
  const double W = page.width_mm(), H = page.height_mm();
  const std::vector<LegendRow> rows = legend_rows(spec);
  size_t longest = 0;
  for (const LegendRow& r : rows) longest = std::max(longest, r.text.size());
  const double legend_w = rows.empty() ? 0.0 : ch * (4.0 + 0.72 * double(longest));
  const bool marks = !spec.y_marks.empty();
  const double right = ch * (marks ? 4.5 : 1.5) + legend_w;
  const double top = ch * (spec.title.empty() ? 1.5 : 3.5);
  const double bottom = ch * (spec.x_label.empty() ? 3.0 : 5.0);
  const Ranges r = ranges(points, spec);
  // The y label goes beyond the widest tick label: as many digits as the largest magnitude, and
  // two more (sign, point) for decimals on a short axis.
  char widest[32];
  std::snprintf(widest, sizeof widest, "%.0f", std::max(std::fabs(r.y0), std::fabs(r.y1)));
  const double digits = double(std::strlen(widest)) + (r.y1 - r.y0 < 10 ? 2.0 : 0.0);
  const double y_label_disp = 2.0 + 0.9 * digits;
  const double left = ch * (spec.y_label.empty() ? y_label_disp : y_label_disp + 1.4);
  const auto fx = [&](double x) { return spec.log_x ? std::log10(std::max(x, 1e-12)) : x; };
  p.vpor(left / W, 1.0 - right / W, bottom / H, 1.0 - top / H);
  p.wind(r.x0, r.x1, r.y0, r.y1);

  page.colour({228, 228, 228});
  p.box(spec.log_x ? "gl" : "g", 0, 0, "g", 0, 0);
  for (double m : spec.y_marks) {
    if (!(m > r.y0 && m < r.y1)) continue;
    page.colour({150, 150, 150});
    const PLFLT mx[2] = {r.x0, r.x1}, my[2] = {m, m};
    p.lsty(2);
    p.line(2, mx, my);
    p.lsty(1);
    page.colour({90, 90, 90});
    p.mtex("rv", 0.6, (m - r.y0) / (r.y1 - r.y0), 0.0, (number(m) + " dB").c_str());
  }
  page.colour({0, 0, 0});
  p.box(spec.log_x ? "bcstl" : "bcnst", 0, 0, "bcnstv", 0, 0);
  if (spec.log_x) {
    const bool sparse = std::floor(r.x1) - std::ceil(r.x0) < 1.0;
    for (int d = int(std::floor(r.x0)); d <= int(std::ceil(r.x1)); ++d) {
      for (double m : {1.0, 2.0, 5.0}) {
        const double lx = d + std::log10(m);
        if (lx < r.x0 || lx > r.x1 || (m > 1.0 && !sparse)) continue;
        p.mtex("b", 1.6, (lx - r.x0) / (r.x1 - r.x0), 0.5, number(std::pow(10.0, lx)).c_str());
      }
    }
  }
  if (!spec.title.empty()) p.mtex("t", 1.6, 0.5, 0.5, spec.title.c_str());
  if (!spec.x_label.empty()) p.mtex("b", 3.4, 0.5, 0.5, spec.x_label.c_str());
  if (!spec.y_label.empty()) p.mtex("l", y_label_disp, 0.5, 0.5, spec.y_label.c_str());

  if (spec.line.size() > 1) {
    std::vector<PLFLT> lx, ly;
    for (const PlotPoint& q : spec.line) {
      lx.push_back(fx(q.x));
      ly.push_back(std::clamp(q.y, r.y0, r.y1));
    }
    page.colour({0, 0, 0});
    p.width(2.0);
    p.line(PLINT(lx.size()), lx.data(), ly.data());
    p.width(1.0);
  }
  // Points grouped by series and outline, drawn in the order they first appear.
  std::vector<std::pair<int, bool>> order;
  std::map<std::pair<int, bool>, std::pair<std::vector<double>, std::vector<double>>> groups;
  for (const PlotPoint& q : points) {
    const std::pair<int, bool> key{q.series, q.outline};
    auto& g = groups[key];
    if (g.first.empty()) order.push_back(key);
    g.first.push_back(fx(q.x));
    g.second.push_back(std::clamp(q.y, r.y0, r.y1));
  }
  for (const auto& key : order) {
    const auto& g = groups[key];
    const int shape = spec.marker_shapes ? series_marker(key.first) : 0;
    page.markers(g.first, g.second, shape, series_colour(key.first), key.second);
  }
  if (!rows.empty()) {
    const double x0 = 1.0 - (legend_w + ch) / W, y1 = 1.0 - top / H;
    const double row_h = 1.7 * ch / H;
    draw_legend(page, rows, x0, 1.0 - ch / W, std::max(0.0, y1 - row_h * double(rows.size())), y1,
                row_h);
  }
  return page.finish();
}

}  // namespace leapcast::accuracy
