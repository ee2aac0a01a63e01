#include "hwsweep_plots.hpp"

#include <plstream.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <vector>

#include "leapcast/accuracy/plot.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::app {

using accuracy::PlotPage;
using accuracy::Rgb;
using hwsweep::Table;

namespace {

const Rgb kBlack{0, 0, 0}, kGrid{225, 225, 225}, kDark{90, 90, 90};
// About the advance of an average character of PLplot's text on these pages, in pixels, for
// sizing pages to their titles (PLplot does not measure strings).
constexpr int kCharPx = 9;

int text_px(const std::string& s) {
  return kCharPx * int(s.size());
}

// The whole page as the world, in pixels with y down, for placing panels, legends and text.
void pixel_world(PlotPage& page, int w, int h) {
  page.pls().vpor(0, 1, 0, 1);
  page.pls().wind(0, w, h, 0);
}

// A viewport over the pixel box (x, y, w, h) of a page of W x H pixels.
void viewport_px(PlotPage& page, int W, int H, int x, int y, int w, int h) {
  page.pls().vpor(double(x) / W, double(x + w) / W, 1.0 - double(y + h) / H, 1.0 - double(y) / H);
}

// Text whose capitals are centred on y; just 0 left-aligned at x, 0.5 centred, 1 right-aligned.
void text_at(PlotPage& page, double x, double y, const std::string& s, Rgb c, double just = 0.0) {
  page.colour(c);
  page.pls().ptex(x, y, 1, 0, just, s.c_str());
}

void fill_rect(PlotPage& page, double x, double y, double w, double h, Rgb c) {
  page.colour(c);
  const PLFLT xs[4] = {x, x + w, x + w, x}, ys[4] = {y, y, y + h, y + h};
  page.pls().fill(4, xs, ys);
}

void line(PlotPage& page, const std::vector<double>& x, const std::vector<double>& y, Rgb c,
          double width = 1.0) {
  page.colour(c);
  page.pls().width(width);
  page.pls().line(PLINT(x.size()), x.data(), y.data());
  page.pls().width(1.0);
}

std::vector<std::string> sorted_values(const Table& t, const std::string& col) {
  std::vector<std::string> v;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    if (std::find(v.begin(), v.end(), t.at(i, col)) == v.end()) v.push_back(t.at(i, col));
  }
  std::sort(v.begin(), v.end(), [](const std::string& x, const std::string& y) {
    const bool nx = !x.empty() && std::isdigit(static_cast<unsigned char>(x[0]));
    const bool ny = !y.empty() && std::isdigit(static_cast<unsigned char>(y[0]));
    if (nx && ny) return std::stod(x) < std::stod(y);
    if (nx != ny) return nx;
    return x > y;  // "on" before "off"
  });
  return v;
}

double nice_step(double range) {
  const double raw = range / 5;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

// The sweep plot's panels: columns by one knob's values, rows by every used combination of the
// others, and the titles naming the knobs that vary.
struct Panels {
  std::string col_knob;
  std::vector<std::string> row_knobs, cols, rows;
  std::string fixed;  // the knobs that do not vary, "name value, ..."
  std::set<std::string> varying;
  std::string row_key(const Table& t, size_t i) const {
    std::string key;
    for (const std::string& k : row_knobs) key += "|" + t.at(i, k);
    return key;
  }
};

const std::vector<std::pair<std::string, std::string>>& panel_knobs() {
  static const std::vector<std::pair<std::string, std::string>> k = {{"mem_latency", "latency"},
                                                                     {"skip_unit", "skip"},
                                                                     {"banks", "banks"},
                                                                     {"mem_ports", "ports"}};
  return k;
}

Panels sweep_panels(const Table& t) {
  // Panel columns: the memory latency, or if it is fixed the first other knob that varies; panel
  // rows: every combination of the remaining knobs that holds points.
  Panels p;
  p.col_knob = "mem_latency";
  for (const char* k : {"mem_latency", "banks", "mem_ports", "skip_unit"}) {
    if (sorted_values(t, k).size() > 1) {
      p.col_knob = k;
      break;
    }
  }
  for (const char* k : {"skip_unit", "banks", "mem_ports", "mem_latency"})
    if (k != p.col_knob) p.row_knobs.push_back(k);
  p.cols = sorted_values(t, p.col_knob);
  std::vector<std::string> rows{""};
  for (const std::string& k : p.row_knobs) {
    std::vector<std::string> next;
    for (const std::string& r : rows)
      for (const std::string& v : sorted_values(t, k)) next.push_back(r + "|" + v);
    rows = next;
  }
  for (const std::string& r : rows) {
    for (size_t i = 0; i < t.rows.size(); ++i) {
      if (p.row_key(t, i) == r) {
        p.rows.push_back(r);
        break;
      }
    }
  }
  for (const auto& [col, name] : panel_knobs()) {
    const auto v = sorted_values(t, col);
    if (v.size() > 1) {
      p.varying.insert(col);
    } else {
      p.fixed += (p.fixed.empty() ? "" : ", ") + name + " " + v[0];
    }
  }
  return p;
}

}  // namespace

Image sweep_plot(const Table& t) {
  const Panels pn = sweep_panels(t);
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  const std::vector<std::string> rays = sorted_values(t, "rays_in_flight");
  double y_max = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) y_max = std::max(y_max, t.number(i, "fps_modelled"));
  const double step = nice_step(std::max(y_max, 1e-3));
  const double y_top = std::ceil(y_max / step) * step;
  const auto panel_title = [&](size_t i) {
    std::string s;
    for (const auto& [col, name] : panel_knobs()) {
      if (pn.varying.count(col)) s += (s.empty() ? "" : ", ") + name + " " + t.at(i, col);
    }
    return s.empty() ? std::string("all points") : s;
  };

  const int pw = 300, ph = 200;         // plot area of a panel
  const int pl = 70, pt = 40, pb = 56;  // panel margins: left (y ticks), top (title), bottom
  const int panel_w = pl + pw + 30, panel_h = pt + ph + pb;
  const int title_h = 64, legend_w = 170;
  const std::string title = "Modelled fps at " + t.at(0, "clock_mhz") + " MHz, " +
                            t.at(0, "phantom") + " " + t.at(0, "size") + "x" + t.at(0, "size") +
                            ", mean of " + t.at(0, "frames") + " view(s)";
  const std::string subtitle = pn.fixed.empty() ? std::string() : "All panels: " + pn.fixed;
  const int W = std::max(
      {int(pn.cols.size()) * panel_w + legend_w + 10, text_px(title) + 24, text_px(subtitle) + 24});
  const int H = title_h + int(pn.rows.size()) * panel_h + 10;
  PlotPage page(W, H);
  plstream& p = page.pls();
  pixel_world(page, W, H);
  text_at(page, 14, 20, title, kBlack);
  text_at(page, 14, 44, subtitle, kDark);

  for (size_t ci = 0; ci < pn.cols.size(); ++ci) {
    for (size_t ri = 0; ri < pn.rows.size(); ++ri) {
      size_t first = 0;
      while (first < t.rows.size() &&
             (t.at(first, pn.col_knob) != pn.cols[ci] || pn.row_key(t, first) != pn.rows[ri]))
        ++first;
      if (first == t.rows.size()) continue;
      const int ox = int(ci) * panel_w + pl, oy = title_h + int(ri) * panel_h + pt;
      viewport_px(page, W, H, ox, oy, pw, ph);
      p.wind(-0.5, double(pipes.size()) - 0.5, 0, y_top);
      page.colour(kGrid);
      p.box("", 0, 0, "g", step, 0);
      page.colour(kBlack);
      p.box("bc", 0, 0, "bcnstv", step, 0);
      for (size_t k = 0; k < pipes.size(); ++k) {
        p.mtex("b", 1.5, (double(k) + 0.5) / double(pipes.size()), 0.5, pipes[k].c_str());
      }
      p.mtex("t", 1.0, 0.0, 0.0, panel_title(first).c_str());
      page.colour(kDark);
      p.mtex("b", 3.2, 0.5, 0.5, "pipelines");
      p.mtex("l", 3.6, 0.5, 0.5, "fps");
      for (size_t s = 0; s < rays.size(); ++s) {
        std::vector<double> xs, ys;
        for (size_t k = 0; k < pipes.size(); ++k) {
          for (size_t i = 0; i < t.rows.size(); ++i) {
            if (t.at(i, pn.col_knob) != pn.cols[ci] || pn.row_key(t, i) != pn.rows[ri] ||
                t.at(i, "pipelines") != pipes[k] || t.at(i, "rays_in_flight") != rays[s])
              continue;
            xs.push_back(double(k));
            ys.push_back(t.number(i, "fps_modelled"));
          }
        }
        if (xs.size() > 1) line(page, xs, ys, accuracy::series_colour(int(s)), 2.0);
        page.markers(xs, ys, 0, accuracy::series_colour(int(s)));
      }
    }
  }
  pixel_world(page, W, H);
  const int lx = int(pn.cols.size()) * panel_w + 10, ly = title_h + pt;
  text_at(page, lx, ly, "Rays in flight", kBlack);
  for (size_t s = 0; s < rays.size(); ++s) {
    const double y = ly + 26 + double(s) * 22;
    const Rgb c = accuracy::series_colour(int(s));
    line(page, {double(lx), double(lx + 30)}, {y, y}, c, 2.0);
    page.markers({lx + 15.0}, {y}, 0, c);
    text_at(page, lx + 40, y, rays[s], kBlack);
  }
  return page.finish();
}

namespace {

Rgb util_colour(double u) {
  const double x = std::clamp(u, 0.0, 1.0);
  const auto mix = [x](int lo, int hi) { return uint8_t(std::lround(lo + x * (hi - lo))); };
  return {mix(255, 20), mix(255, 50), mix(255, 140)};
}

// The points in the map's column order: by pipelines, then rays in flight, latency, skip unit,
// banks and ports, so the bottleneck's move from the datapath units to the shared voxel port
// reads left to right.
std::vector<size_t> util_columns(const Table& t) {
  const std::vector<std::string> keys = {"pipelines", "rays_in_flight", "mem_latency",
                                         "skip_unit", "banks",          "mem_ports"};
  std::vector<std::vector<std::string>> order;
  for (const std::string& k : keys) order.push_back(sorted_values(t, k));
  std::vector<std::vector<size_t>> rank(t.rows.size());
  for (size_t row = 0; row < t.rows.size(); ++row) {
    for (size_t k = 0; k < keys.size(); ++k)
      rank[row].push_back(size_t(std::find(order[k].begin(), order[k].end(), t.at(row, keys[k])) -
                                 order[k].begin()));
  }
  std::vector<size_t> cols(t.rows.size());
  for (size_t i = 0; i < cols.size(); ++i) cols[i] = i;
  std::stable_sort(cols.begin(), cols.end(), [&](size_t a, size_t b) { return rank[a] < rank[b]; });
  return cols;
}

}  // namespace

Image util_plot(const Table& t) {
  std::vector<std::string> units;
  for (const std::string& h : t.header)
    if (h.rfind("util.", 0) == 0) units.push_back(h);
  if (units.empty()) throw InputError("hwsweep merge: the points have no util.* columns");
  const std::vector<size_t> cols = util_columns(t);
  int label_w = 0;
  for (const std::string& u : units) label_w = std::max(label_w, text_px(u.substr(5)));
  const int cw = std::clamp(900 / std::max<int>(1, int(cols.size())), 4, 40), ch = 24;
  const int ox = label_w + 24, oy = 76, map_w = cw * int(cols.size());
  const int map_h = ch * int(units.size());
  const std::string title = "Unit utilisation per design point, " + t.at(0, "phantom") + " " +
                            t.at(0, "size") + "x" + t.at(0, "size");
  const std::string subtitle =
      "Units: share of cycles issuing (per pipeline); vox_mem, ds_mem: share of read slots used";
  const std::string caption =
      "Columns: points by pipelines, then rays in flight, latency, skip, banks, ports";
  const int bar_x = ox + map_w + 30;
  const int W =
      std::max({bar_x + 90, text_px(title) + 24, text_px(caption) + 24, text_px(subtitle) + 24});
  const int H = oy + map_h + 84;
  PlotPage page(W, H);
  pixel_world(page, W, H);
  text_at(page, 14, 20, title, kBlack);
  text_at(page, 14, 44, subtitle, kDark);
  for (size_t u = 0; u < units.size(); ++u) {
    const int y = oy + int(u) * ch;
    text_at(page, ox - 10, y + ch / 2.0, units[u].substr(5), kBlack, 1.0);
    for (size_t c = 0; c < cols.size(); ++c) {
      fill_rect(page, ox + int(c) * cw, y, cw, ch - 1, util_colour(t.number(cols[c], units[u])));
    }
  }
  // Pipeline groups: a separator and the count under each group.
  size_t start = 0;
  for (size_t c = 1; c <= cols.size(); ++c) {
    if (c < cols.size() && t.at(cols[c], "pipelines") == t.at(cols[start], "pipelines")) continue;
    const int x0 = ox + int(start) * cw, x1 = ox + int(c) * cw;
    if (c < cols.size()) {
      line(page, {double(x1), double(x1)}, {oy - 4.0, double(oy + map_h + 4)}, kBlack, 2.0);
    }
    text_at(page, (x0 + x1) / 2.0, oy + map_h + 16, t.at(cols[start], "pipelines") + " pipe",
            kBlack, 0.5);
    start = c;
  }
  text_at(page, 14, oy + map_h + 50, caption, kDark);
  // Colour bar.
  const int steps = 64;
  for (int k = 0; k < steps; ++k) {
    const double y = oy + double(k) * map_h / steps;
    fill_rect(page, bar_x, y, 20, double(map_h) / steps + 0.5,
              util_colour(1.0 - (k + 0.5) / steps));
  }
  text_at(page, bar_x + 28, oy + 4, "100%", kBlack);
  text_at(page, bar_x + 28, oy + map_h / 2.0, "50%", kBlack);
  text_at(page, bar_x + 28, oy + map_h - 4, "0%", kBlack);
  return page.finish();
}

bool has_number(const Table& t, size_t row, const std::string& col) {
  if (t.column(col) < 0) return false;
  const std::string& s = t.at(row, col);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

Image pareto_plot(const Table& t, const std::string& cost_col, const std::string& cost_label) {
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  std::vector<accuracy::PlotPoint> pts;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    if (!has_number(t, i, cost_col)) continue;
    accuracy::PlotPoint p;
    p.x = t.number(i, cost_col);
    p.y = t.number(i, "fps_modelled");
    p.series = int(std::find(pipes.begin(), pipes.end(), t.at(i, "pipelines")) - pipes.begin());
    p.outline = t.at(i, "skip_unit") == "off";
    if (p.x > 0) pts.push_back(p);
  }
  if (pts.empty()) {
    throw InputError("hwsweep merge: no point has a number in " + cost_col +
                     (cost_col == "area_mm2" ? " (no synthesis results: area unknown)" : ""));
  }
  std::vector<accuracy::PlotPoint> front = pts;
  std::sort(front.begin(), front.end(),
            [](const auto& a, const auto& b) { return a.x != b.x ? a.x < b.x : a.y > b.y; });
  std::vector<accuracy::PlotPoint> kept;
  for (const auto& p : front)
    if (kept.empty() || p.y > kept.back().y) kept.push_back(p);
  accuracy::PlotSpec spec;
  spec.log_x = true;
  spec.line = kept;
  spec.width = 900;
  spec.title = "fps against " + cost_label + ", " + t.at(0, "phantom") + " " + t.at(0, "size") +
               "x" + t.at(0, "size");
  spec.x_label = cost_label + " (log)";
  spec.y_label = "fps at " + t.at(0, "clock_mhz") + " MHz";
  for (const std::string& p : pipes) spec.legend.push_back(p + " pipelines");
  spec.marker_shapes = true;
  spec.outline_label = "skip unit off";
  return accuracy::plot(pts, spec);
}

namespace {

struct RoofPoint {
  double x, y, bw, issue;
  int series;
};

// The roofs, once per distinct value, in log-log world coordinates: each port peak as a grey
// diagonal (samples/s = bandwidth / bytes per sample) labelled with its bandwidth, each issue
// rate as a horizontal line in the colour of its pipeline count.
void draw_roofs(PlotPage& page, const std::vector<RoofPoint>& pts, double lx0, double lx1,
                double ly0, double ly1) {
  std::set<long> drawn_bw, drawn_issue;
  for (const RoofPoint& p : pts) {
    if (p.bw > 0 && drawn_bw.insert(std::lround(p.bw / 1e6)).second) {
      // log y = log bw - log x, clipped to the window.
      const double lb = std::log10(p.bw);
      const double xa = std::max(lx0, lb - ly1), xb = std::min(lx1, lb - ly0);
      if (xa < xb) {
        line(page, {xa, xb}, {lb - xa, lb - xb}, kDark, 2.0);
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.1f GB/s ", p.bw / 1e9);
        // Along the diagonal, just above it.
        const double xl = xa + 0.8 * (xb - xa);
        page.colour(kDark);
        page.pls().ptex(xl, lb - xl + 0.06 * (ly1 - ly0), 1, -1, 1.0, buf);
      }
    }
    if (p.issue > 0 && drawn_issue.insert(std::lround(p.issue / 1e3)).second) {
      const double y = std::log10(p.issue);
      if (y <= ly1) line(page, {lx0, lx1}, {y, y}, accuracy::series_colour(p.series), 1.5);
    }
  }
}

}  // namespace

Image roofline_plot(const Table& t) {
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  std::vector<RoofPoint> pts;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double x = t.number(i, "vox_bytes_per_sample"), y = t.number(i, "samples_per_s");
    if (x <= 0 || y <= 0) continue;
    pts.push_back(
        {x, y, t.number(i, "vox_port_peak_gbs") * 1e9, t.number(i, "issue_roof_samples_per_s"),
         int(std::find(pipes.begin(), pipes.end(), t.at(i, "pipelines")) - pipes.begin())});
  }
  if (pts.empty()) throw InputError("hwsweep merge: no point read the voxel memory");
  double x_lo = 1e30, x_hi = 0, y_lo = 1e30, y_hi = 0;
  for (const RoofPoint& p : pts) {
    x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x);
    y_lo = std::min(y_lo, p.y), y_hi = std::max({y_hi, p.y, p.issue});
  }
  const double lx0 = std::floor(std::log10(x_lo / 2)), lx1 = std::ceil(std::log10(x_hi * 2));
  const double ly0 = std::floor(std::log10(y_lo / 2)), ly1 = std::ceil(std::log10(y_hi * 2));
  const int left = 100, top = 70, pw = 640, ph = 420, legend_w = 200;
  const int W = left + pw + legend_w, H = top + ph + 70;
  PlotPage page(W, H);
  plstream& p = page.pls();
  viewport_px(page, W, H, left, top, pw, ph);
  p.wind(lx0, lx1, ly0, ly1);
  page.colour(kGrid);
  p.box("gl", 0, 0, "gl", 0, 0);
  page.colour(kBlack);
  p.box("bcnstl", 0, 0, "bcnstlv", 0, 0);
  page.colour(kDark);
  p.mtex("b", 3.2, 0.5, 0.5, "voxel bytes per sample (log)");
  p.mtex("l", 5.0, 0.5, 0.5, "samples/s (log)");
  draw_roofs(page, pts, lx0, lx1, ly0, ly1);
  for (const RoofPoint& q : pts) {
    page.markers({std::log10(q.x)}, {std::log10(q.y)}, 0, accuracy::series_colour(q.series));
  }
  pixel_world(page, W, H);
  text_at(page, 14, 20,
          "Roofline: samples/s against voxel-port bytes per sample, " + t.at(0, "phantom") + " " +
              t.at(0, "size") + "x" + t.at(0, "size"),
          kBlack);
  text_at(page, 14, 44, "Roofs: voxel port peak (grey diagonals), issue rate (lines by pipelines)",
          kDark);
  const int lx = left + pw + 24;
  for (size_t s = 0; s < pipes.size(); ++s) {
    const double y = top + 10 + double(s) * 24;
    page.markers({lx + 6.0}, {y}, 0, accuracy::series_colour(int(s)));
    text_at(page, lx + 20, y, pipes[s] + " pipelines", kBlack);
  }
  return page.finish();
}

}  // namespace leapcast::app
