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
#include "leapcast/prep/resample.hpp"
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
constexpr double kIsotropic = -1.0;  // resample_mm: the view's finest spacing (view_options)

struct QualityOption {
  std::string name;
  double prefilter_mm = 0.0;
  Gradient gradient = Gradient::kCentral;
  double resample_mm = 0.0;
  // The prepared volume this option renders: the prep-time filter and resampling it applies.
  std::pair<double, double> volume_key() const { return {prefilter_mm, resample_mm}; }
};

std::vector<QualityOption> quality_options() {
  return {{"today", 0.0, Gradient::kCentral},
          {"sobel", 0.0, Gradient::kSobel},
          {"prefilter 0.35", 0.35, Gradient::kCentral},
          {"prefilter 0.5", 0.5, Gradient::kCentral},
          {"prefilter 0.7", 0.7, Gradient::kCentral},
          {"prefilter 0.35 + sobel", 0.35, Gradient::kSobel},
          {"prefilter 0.5 + sobel", 0.5, Gradient::kSobel},
          {"resample iso", 0.0, Gradient::kCentral, kIsotropic},
          {"resample 0.5", 0.0, Gradient::kCentral, 0.5},
          {"resample iso + sobel", 0.0, Gradient::kSobel, kIsotropic}};
}

// The options as one view runs them: "iso" resamples to the view's finest spacing (only the
// slices are refined), and an option whose grid would exceed kMaxGrowth times the view's voxels is
// left out (named in `skipped`): at 0.5 mm the chest CT's 37 M voxels become 586 M, more than the
// machine's memory once prepared and rendered.
constexpr double kMaxGrowth = 5.0;
std::vector<QualityOption> view_options(const std::vector<QualityOption>& opts, const Volume& raw,
                                        std::string* skipped) {
  std::vector<QualityOption> out;
  const double finest = std::min({raw.spacing_mm.x, raw.spacing_mm.y, raw.spacing_mm.z});
  for (QualityOption o : opts) {
    if (o.resample_mm == kIsotropic) o.resample_mm = finest;
    const glm::ivec3 d = prep::resampled_dims(raw, o.resample_mm);
    if (double(d.x) * d.y * d.z > kMaxGrowth * double(raw.voxel_count())) {
      *skipped += (skipped->empty() ? "" : ", ") + o.name;
      continue;
    }
    out.push_back(o);
  }
  return out;
}

std::string file_stem(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == ' ' || c == '+' || c == '.') ? '_' : c;
  std::string squeezed;
  for (char c : out)
    if (!(c == '_' && !squeezed.empty() && squeezed.back() == '_')) squeezed += c;
  return squeezed;
}

// One view of the quality study: the volume before any prefilter, its continuous field where it
// is a phantom, the camera and the prep options for its Ds.
struct QualityView {
  std::string view;
  Volume raw;
  accuracy::HuField continuous;
  Camera camera;
  prep::PrepOptions po;
};

QualityView quality_view(const std::string& name, const AccuracyArgs& a) {
  QualityView q;
  q.view = name;
  if (name == "chest") {
    if (!fs::exists(a.chest)) throw InputError("accuracy: no chest CT at '" + a.chest + "'");
    q.raw = io::read_volume(a.chest);
    q.po.lumen = prep::airway_options();
    q.view = "trachea";
  } else {
    StudyPhantom sp = study_phantom(name, false, a.threads, a.noise_sigma_hu, a.scanner_psf);
    q.view = sp.view.name;
    q.camera = sp.view.camera;
    q.raw = std::move(sp.phantom.volume);
    q.continuous = std::move(sp.phantom.hu_at);
  }
  return q;
}

using PreparedVolumes =
    std::map<std::pair<double, double>,
             std::pair<std::shared_ptr<const Volume>, std::shared_ptr<const DistanceField>>>;
constexpr std::pair<double, double> kRawVolume{0.0, 0.0};

// One prepared volume per prefilter and resampling (in that order, as host/app/session.cpp
// applies them): Ds is built from the volume the backend renders. The chest takes the camera its
// unfiltered prep suggests.
PreparedVolumes prepare_per_volume(QualityView& q, const std::vector<QualityOption>& opts,
                                   bool chest, int threads) {
  PreparedVolumes prepared;
  for (const QualityOption& o : opts) {
    if (prepared.count(o.volume_key())) continue;
    Volume v = prep::resample_volume(prep::prefilter_volume(q.raw, o.prefilter_mm, threads),
                                     o.resample_mm, threads);
    const prep::PrepResult pr = prep::prepare(v, q.po);
    if (chest && o.volume_key() == kRawVolume) q.camera = pr.camera;
    prepared[o.volume_key()] = {std::make_shared<const Volume>(std::move(v)),
                                std::make_shared<const DistanceField>(pr.field)};
  }
  return prepared;
}

// What the software renderer holds for a volume, in MB: its grids at 17 bytes per voxel of the
// grid padded by two voxels a side (the memory check's figure when docs/image-quality.md's study
// was run; the default leap grids take 13, session.cpp) and the int16 volume.
double software_mb(const Volume& v) {
  const glm::ivec3 d = v.dims + glm::ivec3(4);
  return (17.0 * double(d.x) * d.y * d.z + 2.0 * double(v.voxel_count())) / 1e6;
}

// The continuous truth at the default effects, and its row: today's truth (trilinear, double
// precision, the same step and early termination) against it, the reconstruction error no
// setting of today's renderer removes.
Image continuous_truth(const QualityView& q, const PreparedVolumes& prepared, const AccuracyArgs& a,
                       Progress& progress, std::ostringstream& md) {
  const Effects base;
  const auto out_path = [&](const std::string& name) {
    return (fs::path(a.out_dir) / name).string();
  };
  progress.update(q.view + ": continuous truth", 0.0);
  accuracy::ContinuousOptions co;
  co.step_mm = a.truth_step_mm;
  co.gradient_h_mm = a.truth_gradient_h_mm;
  co.early_termination = base.early_termination;
  co.threads = a.threads;
  const Image truth =
      accuracy::render_continuous(q.continuous, q.raw, q.camera, transfer_function_preset("wall"),
                                  Lighting{}, base, a.size, a.size, co);
  progress.finish(q.view + ": continuous truth");
  if (!a.out_dir.empty()) imageio::write_image(truth, out_path(q.view + "_truth.png"));
  RendererOptions ro;
  ro.threads = a.threads;
  ro.params["step_mm"] = std::to_string(a.truth_step_mm);
  ro.params["early_termination"] = std::to_string(base.early_termination);
  auto ref = make_renderer("reference", ro);
  ref->set_volume(prepared.at(kRawVolume).first);
  ref->set_transfer_function(transfer_function_preset("wall"));
  ref->set_effects(base);
  const Frame tri = ref->render(q.camera, a.size, a.size);
  char line[256];
  std::snprintf(line, sizeof line, "| %s | trilinear truth | %.2f | | %.4f | %.2f | | | | |\n",
                q.view.c_str(), psnr_rgb(truth, tri.image), accuracy::ssim(truth, tri.image),
                accuracy::ring_rms(truth, tri.image));
  md << line;
  if (!a.out_dir.empty()) imageio::write_image(tri.image, out_path(q.view + "_trilinear.png"));
  return truth;
}

// Every option's lossless leap frame on the software backend, checked against its pure frame,
// then timed with frames alternating between the options so that load changes hit them alike.
struct TimedOptions {
  std::vector<Frame> frames;
  std::vector<std::vector<double>> ms;
  std::vector<bool> same;  // leap == pure
};

TimedOptions time_options(const QualityView& q, const PreparedVolumes& prepared,
                          const std::vector<QualityOption>& opts, const AccuracyArgs& a,
                          Progress& progress) {
  const Effects base;
  TimedOptions t{std::vector<Frame>(opts.size()), std::vector<std::vector<double>>(opts.size()),
                 std::vector<bool>(opts.size())};
  std::vector<std::unique_ptr<Renderer>> rs;
  for (size_t i = 0; i < opts.size(); ++i) {
    RendererOptions ro;
    ro.threads = a.threads;
    auto r = make_renderer("software", ro);
    const auto& [vol, field] = prepared.at(opts[i].volume_key());
    r->set_volume(vol);
    r->set_distance_field(field);
    r->set_transfer_function(transfer_function_preset("wall"));
    r->set_lighting(Lighting{});
    Effects e = base;
    e.gradient = opts[i].gradient;
    e.prefilter_mm = opts[i].prefilter_mm;
    e.resample_mm = opts[i].resample_mm;
    e.leap = LeapMode::kPure;
    r->set_effects(e);
    const Frame pure = r->render(q.camera, a.size, a.size);
    e.leap = LeapMode::kLossless;
    r->set_effects(e);
    t.frames[i] = r->render(q.camera, a.size, a.size);  // untimed: builds the memory images
    t.same[i] = pure.image.rgba == t.frames[i].image.rgba;
    rs.push_back(std::move(r));
  }
  for (int k = 0; k < a.frames; ++k) {
    progress.update(q.view + ": timing", double(k) / a.frames);
    for (size_t i = 0; i < rs.size(); ++i) {
      t.frames[i] = rs[i]->render(q.camera, a.size, a.size);
      t.ms[i].push_back(t.frames[i].stats.ms);
    }
  }
  progress.finish(q.view + ": timing");
  return t;
}

// A row per option (against the continuous truth where there is one, and against today's time),
// with its image and error map.
void option_rows(const QualityView& q, const PreparedVolumes& prepared,
                 const std::vector<QualityOption>& opts, const TimedOptions& t, const Image& truth,
                 const AccuracyArgs& a, std::ostringstream& md) {
  const bool continuous = bool(q.continuous);
  const double base_ms = median(t.ms[0]);
  const double base_db = continuous ? psnr_rgb(truth, t.frames[0].image) : 0.0;
  for (size_t i = 0; i < opts.size(); ++i) {
    const double ms = median(t.ms[i]);
    const double mb = software_mb(*prepared.at(opts[i].volume_key()).first);
    const Image& im = t.frames[i].image;
    char line[512];
    if (continuous) {
      const double db = psnr_rgb(truth, im);
      std::snprintf(
          line, sizeof line, "| %s | %s | %.2f | %+.2f | %.4f | %.2f | %.1f | %.2f | %.0f | %s |\n",
          q.view.c_str(), opts[i].name.c_str(), db, db - base_db, accuracy::ssim(truth, im),
          accuracy::ring_rms(truth, im), ms, ms / base_ms, mb, t.same[i] ? "yes" : "NO");
    } else {
      std::snprintf(line, sizeof line, "| %s | %s | - | - | - | - | %.1f | %.2f | %.0f | %s |\n",
                    q.view.c_str(), opts[i].name.c_str(), ms, ms / base_ms, mb,
                    t.same[i] ? "yes" : "NO");
    }
    md << line;
    if (!a.out_dir.empty()) {
      const std::string stem =
          (fs::path(a.out_dir) / (q.view + "_" + file_stem(opts[i].name))).string();
      imageio::write_image(im, stem + ".png");
      if (continuous) imageio::write_image(accuracy::error_map(truth, im), stem + "_error.png");
    }
  }
}

// The demo's pipe and colon_b views (half-size phantoms, as `leapcast demo --small`) and the
// chest CT's suggested airway view; every reconstruction option at the default effects, timed
// against today's rendering within one run, and measured against the continuous truth.
int run_quality(const AccuracyArgs& a) {
  Progress progress(a.quiet);
  const std::vector<QualityOption> all_opts = quality_options();
  std::ostringstream md;
  md << "| view | option | PSNR dB vs continuous | gain dB | SSIM | ring LSB | ms (median) | "
        "x today | MB | leap == pure |\n|---|---|---|---|---|---|---|---|---|---|\n";
  io::OutputSet outputs;
  if (!a.out_dir.empty()) outputs.folder(a.out_dir);
  for (const std::string& name : a.scenes) {
    if (name != "pipe" && name != "colon" && name != "chest") {
      throw InputError("accuracy: unknown scene '" + name + "' (valid: pipe, colon, chest)");
    }
    progress.update("scene " + name, 0.0);
    QualityView q = quality_view(name, a);
    std::string skipped;
    const std::vector<QualityOption> opts = view_options(all_opts, q.raw, &skipped);
    const PreparedVolumes prepared = prepare_per_volume(q, opts, name == "chest", a.threads);
    progress.finish("scene " + name);
    Image truth;
    if (q.continuous) truth = continuous_truth(q, prepared, a, progress, md);
    const TimedOptions t = time_options(q, prepared, opts, a, progress);
    option_rows(q, prepared, opts, t, truth, a, md);
    if (!skipped.empty()) {
      md << "| " << q.view << " | " << skipped << " | not run: over " << kMaxGrowth
         << " times the voxels | | | | | | | |\n";
    }
  }
  if (!a.out_dir.empty()) {
    imageio::write_text_file((fs::path(a.out_dir) / "quality.md").string(), md.str());
  }
  outputs.keep();
  std::printf("%s", md.str().c_str());
  return 0;
}

}  // namespace

int run_accuracy(const AccuracyArgs& a) {
  if (a.decompose) return run_decompose(a);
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
