// The design-space plots of `leapcast hwsweep merge` (docs/design-space.md), drawn with PLplot
// from the merged table: fps against pipelines in panels, the unit utilisation map, fps against a
// cost with its Pareto front, and the roofline.
#pragma once

#include <string>

#include "leapcast/hwsweep/hwsweep.hpp"
#include "leapcast/image.hpp"

namespace leapcast::app {

// Modelled fps against pipelines, one line per rays-in-flight value, one panel per memory
// latency (columns) and per skip unit / banks / ports setting (rows).
Image sweep_plot(const hwsweep::Table& t);
// One column per point, one row per pipeline unit, shaded from white (idle) to dark blue (busy
// every cycle).
Image util_plot(const hwsweep::Table& t);
// Modelled fps against the cost in `cost_col` (log), one colour per pipeline count, an outline
// for points without the skip unit, and the front of the points no other point beats on both.
Image pareto_plot(const hwsweep::Table& t, const std::string& cost_col,
                  const std::string& cost_label);
// Samples per second against voxel-port bytes per sample, log-log, under each point's roofs.
Image roofline_plot(const hwsweep::Table& t);

// Whether the cell holds a number (a cost is "unknown" without synthesis results).
bool has_number(const hwsweep::Table& t, size_t row, const std::string& col);

}  // namespace leapcast::app
