// leapcast accuracy: every accuracy knob against the double-precision ground truth, with its cost.
// A study, not a test: it prints and writes figures and asserts nothing about time.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "leapcast/accuracy/continuous.hpp"
#include "leapcast/accuracy/metrics.hpp"
#include "leapcast/prep/prefilter.hpp"
#include "views.hpp"

#include "commands.hpp"
#include "leapcast/accuracy/sweep.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "progress.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

namespace {

accuracy::StudyScene make_scene(const std::string& name, const AccuracyArgs& a) {
  accuracy::StudyScene s;
  s.name = name;
  prep::PrepOptions po;
  Volume volume;
  if (name == "chest") {
    if (!fs::exists(a.chest)) throw InputError("accuracy: no chest CT at '" + a.chest + "'");
    volume = io::read_volume(a.chest);
    po.lumen = prep::airway_options();
  } else {
    prep::PhantomOptions ph;
    ph.kind = name;
    ph.dims = name == "pipe" ? glm::ivec3{128, 128, 54} : glm::ivec3{128, 128, 104};
    ph.threads = a.threads;
    prep::Phantom phantom = prep::make_phantom(ph);
    volume = std::move(phantom.volume);
    s.continuous = std::move(phantom.hu_at);
  }
  const prep::PrepResult pr = prep::prepare(volume, po);
  s.volume = std::make_shared<const Volume>(std::move(volume));
  s.field = std::make_shared<const DistanceField>(pr.field);
  s.camera = pr.camera;
  return s;
}

// One reconstruction option of the image-quality study.
struct QualityOption {
  std::string name;
  double prefilter_mm = 0.0;
  Gradient gradient = Gradient::kCentral;
};

std::vector<QualityOption> quality_options() {
  return {{"today", 0.0, Gradient::kCentral},
          {"sobel", 0.0, Gradient::kSobel},
          {"prefilter 0.35", 0.35, Gradient::kCentral},
          {"prefilter 0.5", 0.5, Gradient::kCentral},
          {"prefilter 0.7", 0.7, Gradient::kCentral},
          {"prefilter 0.35 + sobel", 0.35, Gradient::kSobel},
          {"prefilter 0.5 + sobel", 0.5, Gradient::kSobel}};
}

std::string file_stem(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == ' ' || c == '+' || c == '.') ? '_' : c;
  std::string squeezed;
  for (char c : out)
    if (!(c == '_' && !squeezed.empty() && squeezed.back() == '_')) squeezed += c;
  return squeezed;
}

// The demo's pipe and colon_b views (half-size phantoms, as `leapcast demo --small`) and the
// chest CT's suggested airway view; every reconstruction option at the default effects, timed
// against today's rendering within one run, and measured against the continuous truth.
int run_quality(const AccuracyArgs& a) {
  Progress progress(a.quiet);
  const std::vector<QualityOption> opts = quality_options();
  std::ostringstream md;
  md << "| view | option | PSNR dB vs continuous | gain dB | SSIM | ring LSB | ms (median) | "
        "x today | leap == pure |\n|---|---|---|---|---|---|---|---|---|\n";
  io::OutputSet outputs;
  if (!a.out_dir.empty()) outputs.folder(a.out_dir);
  const auto out_path = [&](const std::string& name) {
    return (fs::path(a.out_dir) / name).string();
  };
  for (const std::string& name : a.scenes) {
    if (name != "pipe" && name != "colon" && name != "chest") {
      throw InputError("accuracy: unknown scene '" + name + "' (valid: pipe, colon, chest)");
    }
    progress.update("scene " + name, 0.0);
    Volume raw;
    accuracy::HuField continuous;
    Camera camera;
    prep::PrepOptions po;
    std::string view = name;
    if (name == "chest") {
      if (!fs::exists(a.chest)) throw InputError("accuracy: no chest CT at '" + a.chest + "'");
      raw = io::read_volume(a.chest);
      po.lumen = prep::airway_options();
      view = "trachea";
    } else {
      prep::PhantomOptions ph;
      ph.kind = name;
      const glm::ivec3 d = prep::default_phantom_dims(name);
      ph.dims = {d.x / 2, d.y / 2, d.z / 2};
      ph.threads = a.threads;
      if (a.noise_sigma_hu >= 0.0) ph.noise_sigma_hu = a.noise_sigma_hu;
      prep::Phantom phantom = prep::make_phantom(ph);
      const std::vector<NamedView> views = phantom_views(name, phantom);
      const NamedView& nv = name == "pipe" ? views.front() : views.at(1);
      view = nv.name;
      camera = nv.camera;
      raw = std::move(phantom.volume);
      continuous = std::move(phantom.hu_at);
    }
    // One prepared volume per prefilter: Ds is built from the volume the backend renders.
    std::map<double, std::pair<std::shared_ptr<const Volume>, std::shared_ptr<const DistanceField>>>
        prepared;
    for (const QualityOption& q : opts) {
      if (prepared.count(q.prefilter_mm)) continue;
      Volume v = prep::prefilter_volume(raw, q.prefilter_mm, a.threads);
      const prep::PrepResult pr = prep::prepare(v, po);
      if (name == "chest" && q.prefilter_mm == 0.0) camera = pr.camera;
      prepared[q.prefilter_mm] = {std::make_shared<const Volume>(std::move(v)),
                                  std::make_shared<const DistanceField>(pr.field)};
    }
    progress.finish("scene " + name);
    const Effects base;
    Image truth;
    if (continuous) {
      progress.update(view + ": continuous truth", 0.0);
      accuracy::ContinuousOptions co;
      co.step_mm = a.truth_step_mm;
      co.gradient_h_mm = a.truth_gradient_h_mm;
      co.early_termination = base.early_termination;
      co.threads = a.threads;
      truth = accuracy::render_continuous(continuous, raw, camera, transfer_function_preset("wall"),
                                          Lighting{}, base, a.size, a.size, co);
      progress.finish(view + ": continuous truth");
      if (!a.out_dir.empty()) imageio::write_image(truth, out_path(view + "_truth.png"));
      // Today's truth (trilinear, double precision, the same step and early termination) against
      // the continuous one: the reconstruction error no setting of today's renderer removes.
      RendererOptions ro;
      ro.threads = a.threads;
      ro.params["step_mm"] = std::to_string(a.truth_step_mm);
      ro.params["early_termination"] = std::to_string(base.early_termination);
      auto ref = make_renderer("reference", ro);
      ref->set_volume(prepared.at(0.0).first);
      ref->set_transfer_function(transfer_function_preset("wall"));
      ref->set_effects(base);
      const Frame tri = ref->render(camera, a.size, a.size);
      char line[256];
      std::snprintf(line, sizeof line, "| %s | trilinear truth | %.2f | | %.4f | %.2f | | | |\n",
                    view.c_str(), psnr_rgb(truth, tri.image), accuracy::ssim(truth, tri.image),
                    accuracy::ring_rms(truth, tri.image));
      md << line;
      if (!a.out_dir.empty()) imageio::write_image(tri.image, out_path(view + "_trilinear.png"));
    }
    std::vector<std::unique_ptr<Renderer>> rs;
    std::vector<Frame> frames(opts.size());
    std::vector<std::vector<double>> ms(opts.size());
    std::vector<bool> same(opts.size());
    for (size_t i = 0; i < opts.size(); ++i) {
      RendererOptions ro;
      ro.threads = a.threads;
      auto r = make_renderer("software", ro);
      const auto& [vol, field] = prepared.at(opts[i].prefilter_mm);
      r->set_volume(vol);
      r->set_distance_field(field);
      r->set_transfer_function(transfer_function_preset("wall"));
      r->set_lighting(Lighting{});
      Effects e = base;
      e.gradient = opts[i].gradient;
      e.prefilter_mm = opts[i].prefilter_mm;
      e.leap = LeapMode::kPure;
      r->set_effects(e);
      const Frame pure = r->render(camera, a.size, a.size);
      e.leap = LeapMode::kLossless;
      r->set_effects(e);
      frames[i] = r->render(camera, a.size, a.size);  // untimed: builds the memory images
      same[i] = pure.image.rgba == frames[i].image.rgba;
      rs.push_back(std::move(r));
    }
    // Timed frames alternate between the options so that load changes hit them alike.
    for (int k = 0; k < a.frames; ++k) {
      progress.update(view + ": timing", double(k) / a.frames);
      for (size_t i = 0; i < rs.size(); ++i) {
        frames[i] = rs[i]->render(camera, a.size, a.size);
        ms[i].push_back(frames[i].stats.ms);
      }
    }
    progress.finish(view + ": timing");
    const auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      const size_t n = v.size();
      return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    const double base_ms = median(ms[0]);
    const double base_db = continuous ? psnr_rgb(truth, frames[0].image) : 0.0;
    for (size_t i = 0; i < opts.size(); ++i) {
      const double t = median(ms[i]);
      char line[512];
      if (continuous) {
        const double db = psnr_rgb(truth, frames[i].image);
        std::snprintf(
            line, sizeof line, "| %s | %s | %.2f | %+.2f | %.4f | %.2f | %.1f | %.2f | %s |\n",
            view.c_str(), opts[i].name.c_str(), db, db - base_db,
            accuracy::ssim(truth, frames[i].image), accuracy::ring_rms(truth, frames[i].image), t,
            t / base_ms, same[i] ? "yes" : "NO");
      } else {
        std::snprintf(line, sizeof line, "| %s | %s | - | - | - | - | %.1f | %.2f | %s |\n",
                      view.c_str(), opts[i].name.c_str(), t, t / base_ms, same[i] ? "yes" : "NO");
      }
      md << line;
      if (!a.out_dir.empty()) {
        const std::string stem = view + "_" + file_stem(opts[i].name);
        imageio::write_image(frames[i].image, out_path(stem + ".png"));
        if (continuous) {
          imageio::write_image(accuracy::error_map(truth, frames[i].image),
                               out_path(stem + "_error.png"));
        }
      }
    }
  }
  if (!a.out_dir.empty()) imageio::write_text_file(out_path("quality.md"), md.str());
  outputs.keep();
  std::printf("%s", md.str().c_str());
  return 0;
}

}  // namespace

int run_accuracy(const AccuracyArgs& a) {
  if (a.quality) return run_quality(a);
  Progress progress(a.quiet);
  std::vector<accuracy::StudyScene> scenes;
  for (const std::string& name : a.scenes) {
    if (name != "pipe" && name != "colon" && name != "chest") {
      throw InputError("accuracy: unknown scene '" + name + "' (valid: pipe, colon, chest)");
    }
    progress.update("scene " + name, 0.0);
    scenes.push_back(make_scene(name, a));
    progress.finish("scene " + name);
  }
  std::vector<accuracy::Setting> settings = accuracy::default_settings();
  if (a.quick) {
    std::erase_if(settings, [](const accuracy::Setting& s) {
      return s.knob != "default" && s.knob != "step" && s.knob != "leap";
    });
  }
  accuracy::StudyOptions o;
  o.size = a.size;
  o.frames = a.frames;
  o.threads = a.threads;
  o.truth_step_mm = a.truth_step_mm;
  o.cycles_size = a.cycles_size;
  const std::vector<accuracy::Row> rows = accuracy::run_study(
      scenes, settings, o, [&](const std::string& w) { progress.update(w, 0.0); });
  progress.finish("study");
  const std::string md = accuracy::rows_markdown(rows);
  // A failed write keeps what was written, but not a folder created and left empty.
  io::OutputSet outputs;
  if (!a.out_dir.empty()) {
    outputs.folder(a.out_dir);
    imageio::write_text_file((fs::path(a.out_dir) / "accuracy.csv").string(),
                             accuracy::rows_csv(rows));
    imageio::write_text_file((fs::path(a.out_dir) / "accuracy.md").string(), md);
    const bool have_cycles =
        std::any_of(rows.begin(), rows.end(), [](const accuracy::Row& r) { return r.cycles > 0; });
    for (const auto& s : scenes) {
      const auto png = [&](const std::string& stem) {
        return (fs::path(a.out_dir) / (stem + "_" + s.name + ".png")).string();
      };
      imageio::write_image(accuracy::pareto_plot(rows, s.name), png("pareto"));
      imageio::write_image(accuracy::pareto_plot(rows, s.name, accuracy::PlotCost::kMs,
                                                 accuracy::PlotTruth::kMatched),
                           png("pareto_same_ert"));
      if (have_cycles) {
        imageio::write_image(accuracy::pareto_plot(rows, s.name, accuracy::PlotCost::kCycles),
                             png("pareto_cycles"));
      }
    }
  }
  outputs.keep();
  std::printf("%s", md.c_str());
  return 0;
}

}  // namespace leapcast::app
