// The accuracy-versus-time study: every knob swept against a double-precision ground truth.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/renderer.hpp"

namespace leapcast::accuracy {

// One scene of the study: what to render and where from.
struct StudyScene {
  std::string name;
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  Camera camera;
  std::string tf = "wall";
};

// One point of a sweep: a backend with its options and the scene's effects.
struct Setting {
  std::string knob;   // "step", "leap", "pos_frac_bits", ..., "ert", "gradient", "backend"
  std::string value;  // the knob's value as text
  std::string backend;
  RendererOptions options;
  Effects effects;
};

// The defaults (Effects{} on software and exact) and, for each knob, its values on the backends
// it applies to. Fixed-point widths apply to exact only.
std::vector<Setting> default_settings();

struct StudyOptions {
  int size = 128;  // square image side
  int frames = 3;  // timed frames per setting (the median is reported)
  int threads = 0;
  double truth_step_mm = 0.03125;  // ground-truth step (reference backend)
  // Modelled accelerator cycles from the systemc backend at cycles_size^2 (scaled to size^2 by
  // the pixel count); 0 = no cycle model. Only used when the build has systemc.
  int cycles_size = 0;
};

struct Row {
  std::string scene, knob, value, backend;
  double psnr_db = 0.0;
  int max_abs = 0;
  double pct_over_1lsb = 0.0;
  double ms = 0.0;  // median wall-clock ms per frame
  double iterations_per_ray = 0.0, samples_per_ray = 0.0;
  double cycles = -1.0;  // modelled cycles per frame at size^2 (-1: not modelled)
  bool pareto = false;   // on its scene's Pareto front of (ms, error)
};

using StudyProgress = std::function<void(const std::string& what)>;

// Renders the truth once per scene, then every setting; marks the Pareto front per scene.
std::vector<Row> run_study(const std::vector<StudyScene>& scenes,
                           const std::vector<Setting>& settings, const StudyOptions& options,
                           const StudyProgress& progress = {});

std::string rows_csv(const std::vector<Row>& rows);
std::string rows_markdown(const std::vector<Row>& rows);
// One Pareto plot per scene: PSNR (clipped at 99 dB for identical images) against ms per frame,
// coloured by knob, the front joined by a line, 40 and 50 dB marked.
Image pareto_plot(const std::vector<Row>& rows, const std::string& scene);
// The knobs in the order they are coloured (legend order).
std::vector<std::string> knob_names();

}  // namespace leapcast::accuracy
