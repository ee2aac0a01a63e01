// Scatter plots of error against cost, drawn straight into an Image (text through imageio).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "leapcast/image.hpp"

namespace leapcast::accuracy {

struct PlotPoint {
  double x = 0.0, y = 0.0;
  int series = 0;        // colour index
  bool outline = false;  // a black ring around the marker (a second property of the point)
};

struct PlotSpec {
  int width = 720, height = 480;
  bool log_x = true;
  double y_min = 0.0, y_max = 0.0;  // equal: from the data
  // Points joined by a line, in the order given (the Pareto front).
  std::vector<PlotPoint> line;
  // Horizontal reference lines (40 and 50 dB), labelled with their value at the right end.
  std::vector<double> y_marks;
  // Text (DejaVu Sans, imageio::draw_text); empty: not drawn, no space taken.
  std::string title, x_label, y_label;
  std::string line_label = "Pareto front";  // the legend entry of `line`
  // Names of the series by index: non-empty draws a legend right of the plot with every named
  // series (empty names are skipped) and the line.
  std::vector<std::string> legend;
  // Markers differ in shape as well as colour (series_marker), so that more than ten series and
  // print in grey stay apart; false: filled 7x7 squares.
  bool marker_shapes = false;
  // Non-empty: a legend entry with an outlined grey marker saying what the outline means.
  std::string outline_label;
};

// Opaque white background, axes with ticks labelled (decades on a log axis), one colour per
// series (series_colour), a marker per point.
Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec);
std::array<uint8_t, 3> series_colour(int series);
// The marker shape of a series when PlotSpec::marker_shapes is set: 0 square, 1 circle,
// 2 triangle up, 3 diamond, 4 triangle down, 5 plus, 6 cross. Chosen so that no two series
// below 70 share both colour and shape.
int series_marker(int series);

// Draws text in the plot font with its top-left corner at (x, y), each font pixel scale x scale;
// vertical: rotated a quarter turn anticlockwise, reading bottom to top from (x, y).
void draw_plot_text(Image& img, int x, int y, const std::string& text,
                    std::array<uint8_t, 3> colour, int scale = 1, bool vertical = false);
int plot_text_width(const std::string& text, int scale = 1);

}  // namespace leapcast::accuracy
