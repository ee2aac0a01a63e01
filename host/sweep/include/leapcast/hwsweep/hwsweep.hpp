// The accelerator design-space sweep as independent jobs: a grid of hardware knobs expands into
// one command line per point (for GNU parallel or a Slurm array), each point writes a one-row CSV,
// and merge gathers the rows. Everything here is plain data and text; rendering a point and
// drawing the plot live in host/app/cmd_hwsweep.cpp.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "leapcast/cost/cost.hpp"
#include "leapcast/stats.hpp"

namespace leapcast::hwsweep {

// The knobs a grid may vary, in the order the plan nests them (the last varies fastest).
// mem_latency sets voxel_mem_latency and ds_mem_latency together (and cannot be combined with
// either); the rest, the unit latencies of leapcast_hw.json among them (shade_cosine_cycles, ...),
// are the hardware backends' parameters of the same name.
const std::vector<std::string>& axis_names();

struct Axis {
  std::string name;
  std::vector<std::string> values;  // canonical text ("8", "on")
};
using Grid = std::vector<Axis>;  // in axis_names() order, only the axes given

// Parses "--grid" specs such as "pipelines=1,2,4,8" (one axis each). Throws InputError naming the
// spec for an unknown axis, a repeated axis, an empty or repeated value, or a value that is not
// a positive integer (a switch for skip_unit, cell_reuse, gradient_block, cache_prefetch and
// ray_wave_sync, in any spelling parse_switch() takes, kept as on or off; 1, 2, 4 or 8 for banks;
// banks or cache for memory; ray_tile may also be 0), and for mem_latency together with
// voxel_mem_latency or ds_mem_latency.
Grid parse_grid(const std::vector<std::string>& specs);

// One point: axis name -> value for every axis of the grid.
using Point = std::map<std::string, std::string>;
std::vector<Point> expand(const Grid& grid);

// Parses a point's NAME=VALUE arguments with the same rules as parse_grid (one value each).
Point parse_point(const std::vector<std::string>& assignments);
// The backend parameters of a point (mem_latency split into the two memory latencies).
std::map<std::string, std::string> backend_params(const Point& point);

// `text` quoted for a POSIX shell when it needs it.
std::string shell_quote(const std::string& text);

struct PlanSettings {
  std::string program;                   // the leapcast executable, as it should be called
  std::vector<std::string> common_args;  // arguments every point gets (phantom, size, prep dir)
  std::string results_dir;
};
// The result file of point `id` (1-based, the line number in the job list and the Slurm array
// task id): <results_dir>/point-<id, 5 digits>.csv.
std::string result_path(const std::string& results_dir, int id);
// One shell command line per point, point i on line i.
std::vector<std::string> plan_lines(const Grid& grid, const PlanSettings& settings);

// What one point measured: the frames of its views on one configuration.
struct PointInfo {
  int id = 0;
  std::string phantom;  // e.g. "colon-small"
  int size = 0;         // image side
  std::vector<std::string> views;
  Point point;              // axes given; absent axes read the value the backend used
  int dims[3] = {0, 0, 0};  // the volume, for sizing the memories
  std::optional<cost::SynthResults> synth;  // rtl/synth/results.json; none: area unknown
};

// A result table: the header and rows of text fields.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 if absent
  // Throws InputError if absent.
  const std::string& at(size_t row, const std::string& name) const;
  double number(size_t row, const std::string& name) const;
};

// Summarises the frames into a one-row table: every knob's value, cycles per frame (mean over
// the views), modelled fps at the clock, per unit util.<stage> (a pipeline's unit: busy /
// (cycles x pipelines); a shared memory port, vox_mem and ds_mem: words served / (cycles x banks x
// ports)), the busiest of them and the stall reason, the shares of cycles lost to bank conflicts
// and idle ray slots, and the cost: energy per frame (no uploads), bytes per sample, bandwidths,
// on-chip memory area, and with synthesis results the logic area, Fmax and fps/mm^2 ("unknown"
// without). docs/design-space.md defines every column. Throws InputError if a frame has no cycle
// counter (not an accelerator backend).
Table summarise(const PointInfo& info, const std::vector<FrameStats>& frames);

// Fills the logic_mm2, area_mm2, fmax_mhz, clock_reachable and fps_per_mm2 columns of every row
// from synthesis results (logic per pipeline, less the skip unit where it is off, plus the row's
// memory_mm2), so rows measured before the results existed can be priced at merge time.
void price_logic(Table& table, const cost::SynthResults& synth);

std::string to_csv(const Table& table);
// Parses CSV text written by to_csv. `what` names the source in errors ("FILE:LINE: ...").
Table parse_csv(const std::string& text, const std::string& what);

// Reads every point-*.csv in `dir` (temporary files of unfinished writers are ignored), checks
// that they share one header and that ids are unique (and, with expect > 0, that ids 1..expect
// are all there), and returns the rows sorted by id. Throws InputError naming the first problem.
Table merge_dir(const std::string& dir, int expect = 0);

// A Markdown table of the main columns, one row per point.
std::string to_markdown(const Table& table);

}  // namespace leapcast::hwsweep
