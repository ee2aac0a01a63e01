// Scatter plots of error against cost, drawn straight into an Image (no plotting dependency).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "leapcast/image.hpp"

namespace leapcast::accuracy {

struct PlotPoint {
  double x = 0.0, y = 0.0;
  int series = 0;  // colour index
};

struct PlotSpec {
  int width = 720, height = 480;
  bool log_x = true;
  double y_min = 0.0, y_max = 0.0;  // equal: from the data
  // Points joined by a line, in the order given (the Pareto front).
  std::vector<PlotPoint> line;
  // Horizontal reference lines (40 and 50 dB).
  std::vector<double> y_marks;
};

// Opaque white background, axes with ticks labelled in a 3x5 pixel font (decades on a log axis),
// one colour per series (series_colour), filled squares for points.
Image plot(const std::vector<PlotPoint>& points, const PlotSpec& spec);
std::array<uint8_t, 3> series_colour(int series);

}  // namespace leapcast::accuracy
