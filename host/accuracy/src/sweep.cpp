#include "leapcast/accuracy/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "leapcast/accuracy/metrics.hpp"
#include "leapcast/accuracy/plot.hpp"

namespace leapcast::accuracy {

namespace {

constexpr double kIdenticalDb = 99.0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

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

}  // namespace

std::vector<std::string> knob_names() {
  return {"default",         "step",           "leap",           "pos_frac_bits", "weight_bits",
          "value_frac_bits", "lut_color_bits", "lut_alpha_bits", "acc_frac_bits", "ert",
          "gradient"};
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
    for (double step : {1.0, 0.5, 0.125, 0.0625}) {
      Effects e;
      e.step_mm = step;
      add("step", fmt(step, "%g"), b, e);
    }
    for (LeapMode m : {LeapMode::kPure, LeapMode::kPaper}) {
      Effects e;
      e.leap = m;
      add("leap", to_string(m), b, e);
    }
    for (double ert : {0.8, 0.9, 0.99, 1.0}) {
      Effects e;
      e.early_termination = ert;
      add("ert", fmt(ert, "%g"), b, e);
    }
    Effects cell;
    cell.gradient = Gradient::kCell;
    add("gradient", "cell", b, cell);
  }
  const std::map<std::string, std::vector<int>> widths = {
      {"pos_frac_bits", {8, 10, 12, 20}},     {"weight_bits", {2, 4, 6, 8, 12}},
      {"value_frac_bits", {0, 2, 4, 12}},     {"lut_color_bits", {4, 6, 10, 12}},
      {"lut_alpha_bits", {6, 8, 10, 14, 16}}, {"acc_frac_bits", {8, 10, 12, 20, 24}}};
  for (const std::string& knob : knob_names()) {
    auto it = widths.find(knob);
    if (it == widths.end()) continue;
    for (int w : it->second)
      add(knob, std::to_string(w), "exact", Effects{}, {{knob, std::to_string(w)}});
  }
  return out;
}

std::vector<Row> run_study(const std::vector<StudyScene>& scenes,
                           const std::vector<Setting>& settings, const StudyOptions& o,
                           const StudyProgress& progress) {
  if (o.size < 1 || o.size > 4096) throw InputError("accuracy: size must be in [1, 4096]");
  if (o.frames < 1 || o.frames > 100) throw InputError("accuracy: frames must be in [1, 100]");
  const bool model_cycles = o.cycles_size > 0 && has_backend("systemc");
  std::vector<Row> rows;
  for (const StudyScene& s : scenes) {
    if (progress) progress(s.name + ": ground truth");
    RendererOptions ro;
    ro.threads = o.threads;
    ro.params["step_mm"] = fmt(o.truth_step_mm, "%.17g");
    Effects truth_fx;  // its step and leap mode are ignored; shading and gradient are the defaults
    const Frame truth = make(s, "reference", ro, truth_fx)->render(s.camera, o.size, o.size);
    std::map<std::string, double> cycles_cache;
    const size_t first = rows.size();
    for (const Setting& st : settings) {
      if (progress) progress(s.name + ": " + st.backend + " " + st.knob + "=" + st.value);
      RendererOptions opt = st.options;
      opt.threads = o.threads;
      auto r = make(s, st.backend, opt, st.effects);
      std::vector<double> ms;
      Frame f;
      for (int k = 0; k < o.frames; ++k) {
        f = r->render(s.camera, o.size, o.size);
        ms.push_back(f.stats.ms);
      }
      Row row;
      row.scene = s.name;
      row.knob = st.knob;
      row.value = st.value;
      row.backend = st.backend;
      const ImageError e = compare(truth.image, f.image);
      row.psnr_db = e.psnr_db;
      row.max_abs = e.max_abs;
      row.pct_over_1lsb = e.pct_over_1lsb;
      row.ms = median(ms);
      row.iterations_per_ray = f.stats.mean_iterations_per_ray();
      row.samples_per_ray = f.stats.rays ? double(f.stats.samples) / double(f.stats.rays) : 0.0;
      if (model_cycles && st.backend == "exact") {
        // Cycles depend on the effects, not on the datapath widths (the RTL has fixed widths).
        const std::string key = fmt(st.effects.step_mm, "%.17g") + to_string(st.effects.leap) +
                                fmt(st.effects.early_termination, "%.17g") +
                                to_string(st.effects.gradient);
        auto it = cycles_cache.find(key);
        if (it == cycles_cache.end()) {
          auto hw = make(s, "systemc", {}, st.effects);
          const Frame hf = hw->render(s.camera, o.cycles_size, o.cycles_size);
          const double scale = double(o.size) * o.size / (double(o.cycles_size) * o.cycles_size);
          it = cycles_cache.emplace(key, hf.stats.counters.at("cycles") * scale).first;
        }
        row.cycles = it->second;
      }
      rows.push_back(row);
    }
    std::vector<double> cost, err;
    for (size_t i = first; i < rows.size(); ++i) {
      cost.push_back(rows[i].ms);
      err.push_back(-std::min(rows[i].psnr_db, kIdenticalDb));
    }
    for (size_t i : pareto_front(cost, err)) rows[first + i].pareto = true;
  }
  return rows;
}

std::string rows_csv(const std::vector<Row>& rows) {
  std::ostringstream os;
  os << "scene,knob,value,backend,psnr_db,max_abs,pct_over_1lsb,ms_median,iterations_per_ray,"
        "samples_per_ray,cycles,pareto\n";
  for (const Row& r : rows) {
    os << r.scene << ',' << r.knob << ',' << r.value << ',' << r.backend << ','
       << (std::isinf(r.psnr_db) ? std::string("inf") : fmt(r.psnr_db, "%.2f")) << ',' << r.max_abs
       << ',' << fmt(r.pct_over_1lsb, "%.3f") << ',' << fmt(r.ms, "%.3f") << ','
       << fmt(r.iterations_per_ray, "%.2f") << ',' << fmt(r.samples_per_ray, "%.2f") << ','
       << (r.cycles < 0 ? std::string("") : fmt(r.cycles, "%.0f")) << ',' << (r.pareto ? 1 : 0)
       << '\n';
  }
  return os.str();
}

std::string rows_markdown(const std::vector<Row>& rows) {
  std::ostringstream os;
  os << "| scene | knob | value | backend | PSNR dB | max abs | % > 1 LSB | ms/frame | iter/ray | "
        "samples/ray | cycles | Pareto |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    os << "| " << r.scene << " | " << r.knob << " | " << r.value << " | " << r.backend << " | "
       << (std::isinf(r.psnr_db) ? std::string("inf") : fmt(r.psnr_db, "%.2f")) << " | "
       << r.max_abs << " | " << fmt(r.pct_over_1lsb, "%.2f") << " | " << fmt(r.ms, "%.2f") << " | "
       << fmt(r.iterations_per_ray, "%.1f") << " | " << fmt(r.samples_per_ray, "%.1f") << " | "
       << (r.cycles < 0 ? std::string("-") : fmt(r.cycles, "%.3g")) << " | "
       << (r.pareto ? "yes" : "") << " |\n";
  }
  return os.str();
}

Image pareto_plot(const std::vector<Row>& rows, const std::string& scene) {
  const std::vector<std::string> knobs = knob_names();
  std::vector<PlotPoint> pts;
  PlotSpec spec;
  spec.y_marks = {40.0, 50.0};
  std::vector<const Row*> front;
  for (const Row& r : rows) {
    if (r.scene != scene) continue;
    const int series = int(std::find(knobs.begin(), knobs.end(), r.knob) - knobs.begin());
    pts.push_back({r.ms, std::min(r.psnr_db, kIdenticalDb), series});
    if (r.pareto) front.push_back(&r);
  }
  std::sort(front.begin(), front.end(), [](const Row* a, const Row* b) { return a->ms < b->ms; });
  for (const Row* r : front) spec.line.push_back({r->ms, std::min(r->psnr_db, kIdenticalDb), 0});
  return plot(pts, spec);
}

}  // namespace leapcast::accuracy
