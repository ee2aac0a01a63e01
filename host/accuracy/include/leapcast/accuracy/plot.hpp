// Plots drawn by PLplot (libplplot-dev) into an Image through its memcairo device: anti-aliased
// lines and text in the system's sans font (DejaVu Sans, fonts-dejavu-core) through Pango. The
// CSVs stay the source of truth; these are pictures of them. plot() draws the scatter plots of
// error or time against cost (bench, accuracy study, design-space Pareto plots); PlotPage is the
// page the design-space panels, utilisation map and roofline draw on with PLplot directly.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/image.hpp"

class plstream;

namespace leapcast::accuracy {

using Rgb = std::array<uint8_t, 3>;

struct PlotPoint {
  double x = 0.0, y = 0.0;
  int series = 0;        // colour index
  bool outline = false;  // a black ring around the marker (a second property of the point)
};

struct PlotSpec {
  int width = 720, height = 480;
  bool log_x = true;
  double x_min = 0.0, x_max = 0.0;  // equal: from the data
  double y_min = 0.0, y_max = 0.0;
  // Points joined by a line, in the order given (the Pareto front).
  std::vector<PlotPoint> line;
  // Horizontal reference lines (40 and 50 dB), labelled with their value at the right end.
  std::vector<double> y_marks;
  // Empty: not drawn, no space taken.
  std::string title, x_label, y_label;
  std::string line_label = "Pareto front";  // the legend entry of `line`
  // Names of the series by index: non-empty draws a legend right of the plot with every named
  // series (empty names are skipped) and the line.
  std::vector<std::string> legend;
  // Markers differ in shape as well as colour (series_marker), so that more than ten series and
  // print in grey stay apart; false: filled squares.
  bool marker_shapes = false;
  // Non-empty: a legend entry with an outlined grey marker saying what the outline means.
  std::string outline_label;
};

// Opaque white background, axes with ticks labelled (decades on a log axis) and a light grid,
// one colour per series (series_colour), a marker per point. Throws std::runtime_error if
// PLplot cannot draw (its cairo driver, plplot-driver-cairo, missing).
Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec);
Rgb series_colour(int series);
// The marker shape of a series when PlotSpec::marker_shapes is set: 0 square, 1 circle,
// 2 triangle up, 3 diamond, 4 triangle down, 5 plus, 6 cross. Chosen so that no two series
// below 70 share both colour and shape.
int series_marker(int series);
// The UTF-8 glyph PLplot draws for a marker shape (plstring), and its outlined form.
const char* marker_glyph(int shape);

// One page of width x height pixels, opaque white, with a PLplot stream drawing on it. PLplot
// keeps global state, so pages are drawn one at a time (the plot commands are single-threaded).
class PlotPage {
 public:
  PlotPage(int width, int height);
  ~PlotPage();
  PlotPage(const PlotPage&) = delete;
  PlotPage& operator=(const PlotPage&) = delete;

  plstream& pls() { return *pls_; }
  // The pen colour of what is drawn next.
  void colour(Rgb c);
  // The page's size in PLplot's millimetres, for laying out text by its character height.
  double width_mm() const { return width_mm_; }
  double height_mm() const { return height_mm_; }
  // Markers of one shape and colour at world points; outline adds a black rim.
  void markers(const std::vector<double>& x, const std::vector<double>& y, int shape, Rgb c,
               bool outline = false, double scale = 1.0);
  // Ends the page; the PlotPage must not draw afterwards.
  Image finish();

 private:
  Image img_;
  std::unique_ptr<plstream> pls_;
  double width_mm_ = 0.0, height_mm_ = 0.0, px_per_mm_ = 1.0;
};

}  // namespace leapcast::accuracy
