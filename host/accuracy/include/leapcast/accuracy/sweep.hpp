// The accuracy-versus-time study: every knob swept against a double-precision ground truth.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/accuracy/continuous.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast::accuracy {

// One scene of the study: what to render and where from.
struct StudyScene {
  std::string name;
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  Camera camera;
  std::string tf = "wall";
  // The continuous object (a phantom's prep::Phantom::hu_at); empty for scanned data, which has
  // none. When set, every setting is also measured against the continuous truth.
  HuField continuous;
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
// it applies to. Fixed-point widths apply to exact only. Knob "combined" changes several effects
// at once (a finer step with early termination at 0.99, 0.999 or off): the settings that
// approach the truth.
std::vector<Setting> default_settings();

struct StudyOptions {
  int size = 128;  // square image side
  int frames = 3;  // timed frames per setting (the median is reported), after one untimed frame
  int threads = 0;
  double truth_step_mm = 0.03125;  // ground-truth step (reference backend)
  // Modelled accelerator cycles from the systemc backend at cycles_size^2 (scaled to size^2 by
  // the pixel count); 0 = no cycle model. Only used when the build has systemc.
  int cycles_size = 0;
  // Also measure every setting against the truth with early termination at the setting's own
  // threshold (one more reference render per distinct threshold), so that the other knobs'
  // error is seen without the light early termination drops.
  bool matched_truth = true;
  // Settings whose renderers are alive at once; their timed frames alternate (bounded so that
  // the chest CT's per-renderer memory images stay affordable).
  int interleave = 6;
  // The continuous truth's step (render_continuous); its early termination is each setting's own.
  double continuous_step_mm = 0.03125;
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
  // Against the truth with early termination at this setting's threshold (NaN: not measured).
  // Rows of backend "reference" are that truth itself measured against the full truth.
  double psnr_matched_db = std::numeric_limits<double>::quiet_NaN();
  int max_abs_matched = -1;
  double pct_matched = std::numeric_limits<double>::quiet_NaN();
  bool pareto_matched = false;     // on the front of (ms, error against the matched truth)
  double early_termination = 1.0;  // the setting's threshold
  // Exact rows: against the float (software) backend with the same effects, i.e. the error of
  // the fixed-point datapath alone (NaN / -1: no float render with these effects in the study).
  double psnr_vs_float_db = std::numeric_limits<double>::quiet_NaN();
  int max_abs_vs_float = -1;
  // Numerical error's SSIM and ring measure (metrics.hpp), against the trilinear truth with the
  // same early termination (NaN: not measured).
  double ssim_matched = std::numeric_limits<double>::quiet_NaN();
  double ring_matched = std::numeric_limits<double>::quiet_NaN();
  // Reconstruction error: against the continuous truth with the same early termination (NaN:
  // the scene has no continuous object). Rows of backend "reference" are the trilinear truth
  // with that threshold against it.
  double psnr_cont_db = std::numeric_limits<double>::quiet_NaN();
  double ssim_cont = std::numeric_limits<double>::quiet_NaN();
  double ring_cont = std::numeric_limits<double>::quiet_NaN();
};

using StudyProgress = std::function<void(const std::string& what)>;

// Renders the truth once per scene (and per early-termination threshold when matched_truth),
// then every setting; marks the Pareto fronts per scene. With matched_truth, one extra row per
// threshold below 1 (backend "reference", knob "truth_ert") measures the truth with early
// termination against the full truth: early termination's own error.
std::vector<Row> run_study(const std::vector<StudyScene>& scenes,
                           const std::vector<Setting>& settings, const StudyOptions& options,
                           const StudyProgress& progress = {});

std::string rows_csv(const std::vector<Row>& rows);
std::string rows_markdown(const std::vector<Row>& rows);

enum class PlotCost { kMs, kCycles };
enum class PlotTruth { kFull, kMatched };
// One Pareto plot per scene: PSNR (clipped at 99 dB for identical images) against the cost,
// coloured and shaped by knob with a legend, the front joined by a line, 40 and 50 dB marked.
// kCycles plots the exact rows (the accelerator's images) that have cycles, against their
// modelled cycles per frame (the front is recomputed on that cost). Rows of backend "reference" are
// left out.
Image pareto_plot(const std::vector<Row>& rows, const std::string& scene,
                  PlotCost cost = PlotCost::kMs, PlotTruth truth = PlotTruth::kFull);
// The knobs in the order they are coloured (legend order).
std::vector<std::string> knob_names();

}  // namespace leapcast::accuracy
