#include "leapcast/accuracy/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "leapcast/accuracy/metrics.hpp"
#include "leapcast/accuracy/plot.hpp"
#include "leapcast/hw/config.hpp"

namespace leapcast::accuracy {

namespace {

constexpr double kIdenticalDb = 99.0;

std::unique_ptr<Renderer> make(const StudyScene& s, const std::string& backend,
                               const RendererOptions& o, const Effects& e) {
  auto r = make_renderer(backend, o);
  r->set_volume(s.volume);
  r->set_distance_field(s.field);
  r->set_transfer_function(transfer_function_preset(s.tf));
  r->set_lighting(Lighting{});
  r->set_effects(e);
  return r;
}

std::string fmt(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

bool has_backend(const std::string& name) {
  const auto n = renderer_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

// Early termination at t >= 1 never fires: one truth serves them all.
double ert_key(double t) {
  return t >= 1.0 ? 1.0 : t;
}

// The effects that change the image or the cycles.
std::string effects_key(const Effects& fx) {
  return fmt(fx.step_mm, "%.17g") + " " + to_string(fx.leap) + " " +
         fmt(ert_key(fx.early_termination), "%.17g") + " " + to_string(fx.gradient) + " " +
         to_string(fx.shading);
}

std::string opt(double v, const char* f) {
  return std::isnan(v) ? std::string("") : fmt(v, f);
}

std::string psnr_text(double db) {
  if (std::isnan(db)) return "";
  return std::isinf(db) ? std::string("inf") : fmt(db, "%.2f");
}

void mark_front(std::vector<Row>& rows, size_t first, bool matched) {
  std::vector<double> cost, err;
  std::vector<size_t> index;
  for (size_t i = first; i < rows.size(); ++i) {
    if (rows[i].backend == "reference") continue;
    const double db = matched ? rows[i].psnr_matched_db : rows[i].psnr_db;
    if (std::isnan(db)) continue;
    cost.push_back(rows[i].ms);
    err.push_back(-std::min(db, kIdenticalDb));
    index.push_back(i);
  }
  for (size_t k : pareto_front(cost, err)) {
    (matched ? rows[index[k]].pareto_matched : rows[index[k]].pareto) = true;
  }
}

// The value cached under `key`, built by `build()` on first use.
template <class Key, class Value, class Build>
const Value& cached(std::map<Key, Value>& cache, const Key& key, Build&& build) {
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, build()).first;
  return it->second;
}

// One scene's references, each rendered once on first use: the trilinear truths by early-
// termination threshold (1 is the ground truth), the continuous truths, and the modelled cycles
// by effects.
class SceneStudy {
 public:
  SceneStudy(const StudyScene& s, const StudyOptions& o, const StudyProgress& progress)
      : s_(s), o_(o), progress_(progress) {}

  const Frame& truth(double ert) {
    const double key = ert_key(ert);
    return cached(truths_, key, [&] {
      say("ground truth", key);
      RendererOptions ro;
      ro.threads = o_.threads;
      ro.params["step_mm"] = fmt(o_.truth_step_mm, "%.17g");
      if (key < 1.0) ro.params["early_termination"] = fmt(key, "%.17g");
      // Its step and leap mode are ignored; shading and gradient are the defaults.
      return make(s_, "reference", ro, Effects{})->render(s_.camera, o_.size, o_.size);
    });
  }
  const std::map<double, Frame>& truths() const { return truths_; }

  const Image& continuous_truth(double ert) {
    const double key = ert_key(ert);
    return cached(continuous_, key, [&] {
      say("continuous truth", key);
      ContinuousOptions co;
      co.step_mm = o_.continuous_step_mm;
      co.early_termination = key;
      co.threads = o_.threads;
      return render_continuous(s_.continuous, *s_.volume, s_.camera,
                               transfer_function_preset(s_.tf), Lighting{}, Effects{}, o_.size,
                               o_.size, co);
    });
  }
  // The row's errors against the continuous truth, where the scene has one.
  void measure_continuous(Row& row, const Image& im, double ert) {
    if (!s_.continuous) return;
    const Image& ct = continuous_truth(ert);
    row.psnr_cont_db = psnr_rgb(ct, im);
    row.ssim_cont = ssim(ct, im);
    row.ring_cont = ring_rms(ct, im);
  }

  // Cycles depend on the effects, not on the datapath widths (the RTL has fixed widths).
  double cycles_of(const Effects& fx) {
    const std::string key = effects_key(fx);
    return cached(cycles_, key, [&] {
      if (progress_) progress_(s_.name + ": systemc cycles, " + key);
      auto hw = make(s_, "systemc", {}, fx);
      const Frame hf = hw->render(s_.camera, o_.cycles_size, o_.cycles_size);
      const double scale = double(o_.size) * o_.size / (double(o_.cycles_size) * o_.cycles_size);
      return hf.stats.counters.at("cycles") * scale;
    });
  }

 private:
  void say(const char* truth, double ert) const {
    if (progress_) progress_(s_.name + ": " + truth + ", early termination " + fmt(ert, "%g"));
  }

  const StudyScene& s_;
  const StudyOptions& o_;
  const StudyProgress& progress_;
  std::map<double, Frame> truths_;
  std::map<double, Image> continuous_;
  std::map<std::string, double> cycles_;
};

void check_study_options(const StudyOptions& o) {
  if (o.size < 1 || o.size > 4096) throw InputError("accuracy: size must be in [1, 4096]");
  if (o.frames < 1 || o.frames > 100) throw InputError("accuracy: frames must be in [1, 100]");
  if (o.cycles_size < 0 || o.cycles_size > 4096) {
    throw InputError("accuracy: cycles size must be in [0, 4096]");
  }
  if (o.interleave < 1) throw InputError("accuracy: interleave must be at least 1");
}

// Settings [c0, c1) rendered side by side: one untimed frame each, then `frames` timed frames
// alternating between them so that load changes hit them alike. Returns each one's last frame
// and its frame times.
void render_group(const StudyScene& s, const std::vector<Setting>& settings, size_t c0, size_t c1,
                  const StudyOptions& o, const StudyProgress& progress, std::vector<Frame>* frames,
                  std::vector<std::vector<double>>* ms) {
  std::vector<std::unique_ptr<Renderer>> rs;
  frames->assign(c1 - c0, Frame{});
  ms->assign(c1 - c0, {});
  for (size_t i = c0; i < c1; ++i) {
    const Setting& st = settings[i];
    if (progress) progress(s.name + ": " + st.backend + " " + st.knob + "=" + st.value);
    RendererOptions opt = st.options;
    opt.threads = o.threads;
    rs.push_back(make(s, st.backend, opt, st.effects));
    // Untimed: the first frame builds the backend's memory images.
    (*frames)[i - c0] = rs.back()->render(s.camera, o.size, o.size);
  }
  for (int k = 0; k < o.frames; ++k) {
    for (size_t j = 0; j < rs.size(); ++j) {
      (*frames)[j] = rs[j]->render(s.camera, o.size, o.size);
      (*ms)[j].push_back((*frames)[j].stats.ms);
    }
  }
}

// One setting's row: its errors against the truths, its median time and its counts.
// `float_images` holds the software backend's images by effects, for the exact rows'
// fixed-point-only error.
Row setting_row(SceneStudy& study, const StudyScene& s, const Setting& st, const Frame& f,
                const std::vector<double>& ms, const StudyOptions& o, bool model_cycles,
                std::map<std::string, Image>& float_images) {
  const Frame& full = study.truth(1.0);
  Row row;
  row.scene = s.name;
  row.knob = st.knob;
  row.value = st.value;
  row.backend = st.backend;
  row.early_termination = ert_key(st.effects.early_termination);
  const ImageError e = compare(full.image, f.image);
  row.psnr_db = e.psnr_db;
  row.max_abs = e.max_abs;
  row.pct_over_1lsb = e.pct_over_1lsb;
  if (o.matched_truth) {
    const ImageError m = compare(study.truth(st.effects.early_termination).image, f.image);
    row.psnr_matched_db = m.psnr_db;
    row.max_abs_matched = m.max_abs;
    row.pct_matched = m.pct_over_1lsb;
    const Image& mt = study.truth(st.effects.early_termination).image;
    row.ssim_matched = ssim(mt, f.image);
    row.ring_matched = ring_rms(mt, f.image);
  }
  study.measure_continuous(row, f.image, st.effects.early_termination);
  row.ms = median(ms);
  row.iterations_per_ray = f.stats.mean_iterations_per_ray();
  row.samples_per_ray = f.stats.rays ? double(f.stats.samples) / double(f.stats.rays) : 0.0;
  if (model_cycles) row.cycles = study.cycles_of(st.effects);
  if (st.backend == "software" && st.options.params.empty()) {
    float_images.emplace(effects_key(st.effects), f.image);
  } else if (st.backend == "exact") {
    auto fl = float_images.find(effects_key(st.effects));
    if (fl != float_images.end()) {
      const ImageError d = compare(fl->second, f.image);
      row.psnr_vs_float_db = d.psnr_db;
      row.max_abs_vs_float = d.max_abs;
    }
  }
  return row;
}

// The trilinear truth itself against the continuous one: the reconstruction error that no
// setting of today's renderer can go below.
Row trilinear_truth_row(SceneStudy& study, const StudyScene& s) {
  const Frame& full = study.truth(1.0);
  Row row;
  row.scene = s.name;
  row.knob = "truth";
  row.value = "trilinear";
  row.backend = "reference";
  row.psnr_db = std::numeric_limits<double>::infinity();
  row.ms = full.stats.ms;
  study.measure_continuous(row, full.image, 1.0);
  return row;
}

// Each matched truth (early termination below 1) against the ground truth.
void add_truth_ert_rows(SceneStudy& study, const StudyScene& s, std::vector<Row>& rows) {
  const Frame& full = study.truth(1.0);
  for (const auto& [ert, f] : study.truths()) {
    if (ert >= 1.0) continue;
    Row row;
    row.scene = s.name;
    row.knob = "truth_ert";
    row.value = fmt(ert, "%g");
    row.backend = "reference";
    row.early_termination = ert;
    const ImageError e = compare(full.image, f.image);
    row.psnr_db = e.psnr_db;
    row.max_abs = e.max_abs;
    row.pct_over_1lsb = e.pct_over_1lsb;
    row.psnr_matched_db = std::numeric_limits<double>::infinity();
    row.max_abs_matched = 0;
    row.pct_matched = 0.0;
    study.measure_continuous(row, f.image, ert);
    row.ms = f.stats.ms;
    row.iterations_per_ray = f.stats.mean_iterations_per_ray();
    row.samples_per_ray = f.stats.rays ? double(f.stats.samples) / double(f.stats.rays) : 0.0;
    rows.push_back(row);
  }
}

}  // namespace

std::vector<std::string> knob_names() {
  return {"default",         "step",           "leap",           "pos_frac_bits", "weight_bits",
          "value_frac_bits", "lut_color_bits", "lut_alpha_bits", "acc_frac_bits", "ert",
          "gradient",        "combined"};
}

std::vector<Setting> default_settings() {
  std::vector<Setting> out;
  const auto add = [&](const std::string& knob, const std::string& value, const std::string& b,
                       const Effects& e, std::map<std::string, std::string> params = {}) {
    Setting s;
    s.knob = knob;
    s.value = value;
    s.backend = b;
    s.effects = e;
    s.options.params = std::move(params);
    out.push_back(std::move(s));
  };
  for (const char* b : {"software", "exact"}) {
    add("default", "default", b, Effects{});
    for (double step : {1.0, 0.5, 0.125, 0.0625, 0.03125}) {
      Effects e;
      e.step_mm = step;
      add("step", fmt(step, "%g"), b, e);
    }
    for (LeapMode m : {LeapMode::kPure, LeapMode::kPaper}) {
      Effects e;
      e.leap = m;
      add("leap", to_string(m), b, e);
    }
    for (double ert : {0.8, 0.9, 0.99, 0.999, 1.0}) {
      Effects e;
      e.early_termination = ert;
      add("ert", fmt(ert, "%g"), b, e);
    }
    Effects cell;
    cell.gradient = Gradient::kCell;
    add("gradient", "cell", b, cell);
    // The fixed-point datapath has no Sobel gradient (docs/image-quality.md).
    if (std::string(b) == "software") {
      Effects sobel;
      sobel.gradient = Gradient::kSobel;
      add("gradient", "sobel", b, sobel);
    }
    for (double step : {0.125, 0.0625}) {
      for (double ert : {0.99, 0.999, 1.0}) {
        Effects e;
        e.step_mm = step;
        e.early_termination = ert;
        add("combined", "step " + fmt(step, "%g") + " ert " + fmt(ert, "%g"), b, e);
      }
    }
  }
  const std::map<std::string, std::vector<int>> widths = {
      {"pos_frac_bits", {8, 10, 12, 20}},     {"weight_bits", {2, 4, 6, 8, 12}},
      {"value_frac_bits", {0, 2, 4, 12}},     {"lut_color_bits", {4, 6, 10, 12}},
      {"lut_alpha_bits", {6, 8, 10, 14, 16}}, {"acc_frac_bits", {8, 10, 12, 20, 24}}};
  for (const std::string& knob : knob_names()) {
    auto it = widths.find(knob);
    if (it == widths.end()) continue;
    for (int w : it->second) {
      std::map<std::string, std::string> params{{knob, std::to_string(w)}};
      std::string value = std::to_string(w);
      // The weights are the top bits of the position fraction: they cannot be wider.
      if (knob == "pos_frac_bits" && w < hw::kWeightBits) {
        params["weight_bits"] = value;
        value += " (weights " + value + ")";
      }
      add(knob, value, "exact", Effects{}, std::move(params));
    }
  }
  return out;
}

std::vector<Row> run_study(const std::vector<StudyScene>& scenes,
                           const std::vector<Setting>& settings, const StudyOptions& o,
                           const StudyProgress& progress) {
  check_study_options(o);
  const bool model_cycles = o.cycles_size > 0 && has_backend("systemc");
  std::vector<Row> rows;
  // Per scene: the ground truth first, then the settings in groups of --interleave, then the
  // truths' own rows, then the Pareto fronts.
  for (const StudyScene& s : scenes) {
    SceneStudy study(s, o, progress);
    study.truth(1.0);
    std::map<std::string, Image> float_images;
    const size_t first = rows.size();
    for (size_t c0 = 0; c0 < settings.size(); c0 += size_t(o.interleave)) {
      const size_t c1 = std::min(settings.size(), c0 + size_t(o.interleave));
      std::vector<Frame> frames;
      std::vector<std::vector<double>> ms;
      render_group(s, settings, c0, c1, o, progress, &frames, &ms);
      for (size_t i = c0; i < c1; ++i) {
        rows.push_back(setting_row(study, s, settings[i], frames[i - c0], ms[i - c0], o,
                                   model_cycles, float_images));
      }
    }
    if (s.continuous) rows.push_back(trilinear_truth_row(study, s));
    if (o.matched_truth) add_truth_ert_rows(study, s, rows);
    mark_front(rows, first, false);
    if (o.matched_truth) mark_front(rows, first, true);
  }
  return rows;
}

std::string rows_csv(const std::vector<Row>& rows) {
  std::ostringstream os;
  os << "scene,knob,value,backend,psnr_db,max_abs,pct_over_1lsb,ms_median,iterations_per_ray,"
        "samples_per_ray,cycles,pareto,early_termination,psnr_matched_db,max_abs_matched,"
        "pct_matched,pareto_matched,psnr_vs_float_db,max_abs_vs_float,ssim_matched,ring_matched,"
        "psnr_continuous_db,ssim_continuous,ring_continuous\n";
  for (const Row& r : rows) {
    os << r.scene << ',' << r.knob << ',' << r.value << ',' << r.backend << ','
       << psnr_text(r.psnr_db) << ',' << r.max_abs << ',' << fmt(r.pct_over_1lsb, "%.3f") << ','
       << fmt(r.ms, "%.3f") << ',' << fmt(r.iterations_per_ray, "%.2f") << ','
       << fmt(r.samples_per_ray, "%.2f") << ','
       << (r.cycles < 0 ? std::string("") : fmt(r.cycles, "%.0f")) << ',' << (r.pareto ? 1 : 0)
       << ',' << fmt(r.early_termination, "%g") << ',' << psnr_text(r.psnr_matched_db) << ','
       << (r.max_abs_matched < 0 ? std::string("") : std::to_string(r.max_abs_matched)) << ','
       << (std::isnan(r.pct_matched) ? std::string("") : fmt(r.pct_matched, "%.3f")) << ','
       << (r.pareto_matched ? 1 : 0) << ',' << psnr_text(r.psnr_vs_float_db) << ','
       << (r.max_abs_vs_float < 0 ? std::string("") : std::to_string(r.max_abs_vs_float)) << ','
       << opt(r.ssim_matched, "%.4f") << ',' << opt(r.ring_matched, "%.3f") << ','
       << psnr_text(r.psnr_cont_db) << ',' << opt(r.ssim_cont, "%.4f") << ','
       << opt(r.ring_cont, "%.3f") << '\n';
  }
  return os.str();
}

std::string rows_markdown(const std::vector<Row>& rows) {
  std::ostringstream os;
  os << "| scene | knob | value | backend | PSNR dB | max abs | % > 1 LSB | PSNR dB, same ERT | "
        "max abs, same ERT | SSIM, same ERT | ring, same ERT | PSNR dB vs continuous | "
        "SSIM vs continuous | ring vs continuous | PSNR dB vs float | ms/frame | iter/ray | "
        "samples/ray | cycles | Pareto |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const std::string front = std::string(r.pareto ? "yes" : "") +
                              (r.pareto && r.pareto_matched ? ", " : "") +
                              (r.pareto_matched ? "same ERT" : "");
    os << "| " << r.scene << " | " << r.knob << " | " << r.value << " | " << r.backend << " | "
       << psnr_text(r.psnr_db) << " | " << r.max_abs << " | " << fmt(r.pct_over_1lsb, "%.2f")
       << " | " << psnr_text(r.psnr_matched_db) << " | "
       << (r.max_abs_matched < 0 ? std::string("") : std::to_string(r.max_abs_matched)) << " | "
       << opt(r.ssim_matched, "%.4f") << " | " << opt(r.ring_matched, "%.2f") << " | "
       << psnr_text(r.psnr_cont_db) << " | " << opt(r.ssim_cont, "%.4f") << " | "
       << opt(r.ring_cont, "%.2f") << " | " << psnr_text(r.psnr_vs_float_db) << " | "
       << fmt(r.ms, "%.2f") << " | " << fmt(r.iterations_per_ray, "%.1f") << " | "
       << fmt(r.samples_per_ray, "%.1f") << " | "
       << (r.cycles < 0 ? std::string("-") : fmt(r.cycles, "%.3g")) << " | " << front << " |\n";
  }
  return os.str();
}

Image pareto_plot(const std::vector<Row>& rows, const std::string& scene, PlotCost cost,
                  PlotTruth truth) {
  const std::vector<std::string> knobs = knob_names();
  const bool matched = truth == PlotTruth::kMatched;
  std::vector<PlotPoint> pts;
  PlotSpec spec;
  spec.width = 1000;
  spec.height = 620;
  spec.y_marks = {40.0, 50.0};
  spec.marker_shapes = true;
  spec.legend = knobs;
  spec.outline_label = "exact (fixed point)";
  spec.title = scene + (matched ? ": PSNR against the truth with the same ERT"
                                : ": PSNR against the ground truth");
  spec.x_label = cost == PlotCost::kMs ? "software ms per frame (median, log scale)"
                                       : "modelled accelerator cycles per frame (log scale)";
  spec.y_label = matched ? "PSNR dB, same early termination" : "PSNR dB (99 = identical)";
  std::vector<double> xs, err;
  for (const Row& r : rows) {
    if (r.scene != scene || r.backend == "reference") continue;
    if (cost == PlotCost::kCycles && r.backend != "exact") continue;  // the accelerator's images
    const double db = matched ? r.psnr_matched_db : r.psnr_db;
    const double x = cost == PlotCost::kMs ? r.ms : r.cycles;
    if (std::isnan(db) || !(x > 0.0)) continue;
    const int series = int(std::find(knobs.begin(), knobs.end(), r.knob) - knobs.begin());
    pts.push_back({x, std::min(db, kIdenticalDb), series, r.backend == "exact"});
    xs.push_back(x);
    err.push_back(-std::min(db, kIdenticalDb));
  }
  for (size_t i : pareto_front(xs, err)) spec.line.push_back({xs[i], -err[i], 0});
  return plot(pts, spec);
}

}  // namespace leapcast::accuracy
