// leapcast bench --tf-edits: the electronic biopsy's interaction, a scripted sequence of 20 TF
// edits at one fixed view inside the colon (an opacity threshold swept, then ramps of several
// widths), timed from the edit to its first lossless leap frame, with each frame checked against
// pure byte for byte. A benchmark, not a test: it prints figures and asserts nothing about time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/renderer.hpp"
#include "progress.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

namespace {

struct Edit {
  std::string label;
  TransferFunction tf;
};

// A ramp from fully transparent at `start` HU to `alpha` per mm at start + width, mucosa-coloured,
// with the denser tissue behind it brighter and opaque: the shape of the biopsy preset.
TransferFunction ramp(double start, double width, double alpha) {
  return TransferFunction({{start, 0.85, 0.55, 0.45, 0.0},
                           {start + width, 0.9, 0.6, 0.5, alpha},
                           {start + width + 300.0, 1.0, 0.9, 0.8, 1.0},
                           {3071.0, 1.0, 1.0, 1.0, 1.0}},
                          "edit");
}

// The scripted sequence: ten thresholds swept through the wall's HU range (each a new transparent
// prefix), then ten ramps: widths dragged at one threshold (same prefix, new opacities) and
// translucent ramps at new thresholds.
std::vector<Edit> edit_sequence() {
  std::vector<Edit> out;
  char label[64];
  for (int k = 0; k < 10; ++k) {
    const double t = -600.0 + 60.0 * k;
    std::snprintf(label, sizeof label, "threshold %.0f", t);
    out.push_back({label, ramp(t, 100.0, 0.8)});
  }
  for (double w : {25.0, 50.0, 200.0, 400.0, 800.0}) {
    std::snprintf(label, sizeof label, "ramp -300 +%.0f", w);
    out.push_back({label, ramp(-300.0, w, 0.3)});
  }
  for (double t : {-450.0, -150.0, -50.0, 50.0, -250.0}) {
    std::snprintf(label, sizeof label, "ramp %.0f +150", t);
    out.push_back({label, ramp(t, 150.0, 0.15)});
  }
  return out;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Row {
  std::string config, label;
  int transparent_up_to = 0;
  double latency_ms = 0.0, cell_distance_ms = 0.0, frame_ms = 0.0, pure_ms = 0.0;
  double iterations_per_ray = 0.0;
  double dma_bytes = -1.0, device_ms = -1.0;  // the accelerator model only: the edit's DMA, cycles
  std::string status;
  bool identical = false;
};

struct Config {
  std::string name, backend;
  RendererOptions options;
  int size = 0;
};

// The software backend with the brick bound (the default) and with the exact cell distance it
// replaced, for a before/after within one run; the accelerator model with --hw. Bad --param
// values fail here, before any phantom is built.
std::vector<Config> edit_configs(const BenchArgs& a, int size, int threads) {
  std::vector<Config> configs;
  RendererOptions base;
  base.threads = threads;
  for (const std::string& p : a.params) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--param: expected NAME=VALUE");
    base.params[p.substr(0, eq)] = p.substr(eq + 1);
  }
  configs.push_back({"software", "software", base, size});
  if (!base.params.count("cell_distance")) {
    RendererOptions exact = base;
    exact.params["cell_distance"] = "exact";
    configs.push_back({"software (exact cell distance)", "software", exact, size});
  }
  // The cycle-level model runs at --hw-sizes' first size: it simulates every cycle.
  const int hw_size = a.hw_sizes.empty() ? 64 : std::stoi(a.hw_sizes.front());
  if (a.hw)
    configs.push_back({"systemc at " + std::to_string(hw_size) + "x" + std::to_string(hw_size),
                       "systemc", RendererOptions{threads, {}}, hw_size});
  for (const Config& c : configs) make_renderer(c.backend, c.options);
  return configs;
}

// Pure's frames, once per edit and reference backend, are what each configuration's leap frames
// must equal: software's own pure, and for the accelerator model the fixed-point `exact` backend,
// which it matches bit for bit. Each backend and size is rendered once, on first use.
class PureFrames {
 public:
  struct Frames {
    std::vector<Image> images;
    std::vector<double> ms;
  };
  PureFrames(const PreparedPhantom& pp, const Camera& camera, const std::vector<Edit>& edits,
             int threads, Progress& progress)
      : pp_(pp), camera_(camera), edits_(edits), threads_(threads), progress_(progress) {}

  const Frames& get(const std::string& backend, int side) {
    const std::string key = backend + "@" + std::to_string(side);
    auto it = frames_.find(key);
    if (it != frames_.end()) return it->second;
    Frames ref;
    auto pure = make_renderer(backend, RendererOptions{threads_, {}});
    pure->set_volume(pp_.volume);
    Effects pure_fx;
    pure_fx.leap = LeapMode::kPure;
    pure->set_effects(pure_fx);
    for (const Edit& e : edits_) {
      progress_.update("pure, " + backend, double(ref.ms.size()) / double(edits_.size()));
      pure->set_transfer_function(e.tf);
      Frame f = pure->render(camera_, side, side);
      ref.images.push_back(std::move(f.image));
      ref.ms.push_back(f.stats.ms);
    }
    progress_.finish("pure, " + backend);
    return frames_.emplace(key, std::move(ref)).first->second;
  }

 private:
  const PreparedPhantom& pp_;
  const Camera& camera_;
  const std::vector<Edit>& edits_;
  int threads_;
  Progress& progress_;
  std::map<std::string, Frames> frames_;
};

// One configuration through the whole sequence: per edit, the time from the edit to its first
// frame, then `frames` later frames, each compared with `want`.
std::vector<Row> time_edits(const Config& c, const PreparedPhantom& pp, const Camera& camera,
                            const std::vector<Edit>& edits, const std::vector<Image>& want,
                            const std::vector<double>& pure_ms, int frames, Progress& progress) {
  std::vector<Row> rows;
  auto r = make_renderer(c.backend, c.options);
  r->set_volume(pp.volume);
  r->set_distance_field(pp.field);
  // The view as it is before the first edit, so that the sequence starts warm.
  r->set_transfer_function(transfer_function_preset("wall"));
  r->render(camera, c.size, c.size);
  for (size_t k = 0; k < edits.size(); ++k) {
    progress.update("tf edits, " + c.name, double(k) / double(edits.size()));
    Row row;
    row.config = c.name;
    row.label = edits[k].label;
    row.transparent_up_to = edits[k].tf.transparent_up_to();
    const auto t0 = std::chrono::steady_clock::now();
    r->set_transfer_function(edits[k].tf);
    Frame f = r->render(camera, c.size, c.size);
    row.latency_ms = ms_since(t0);
    const auto cd = f.stats.counters.find("cell_distance_ms");
    row.cell_distance_ms = cd == f.stats.counters.end() ? 0.0 : cd->second;
    row.status = f.stats.leap_status;
    if (const auto d = f.stats.counters.find("dma_in_bytes"); d != f.stats.counters.end()) {
      row.dma_bytes = d->second;
      row.device_ms = f.stats.counters.at("frame_time_ms");
    }
    row.identical = f.image.rgba == want[k].rgba;
    std::vector<double> later;
    for (int n = 0; n < frames; ++n) {
      const Frame g = r->render(camera, c.size, c.size);
      row.identical = row.identical && g.image.rgba == want[k].rgba;
      later.push_back(g.stats.ms);
    }
    row.frame_ms = median(later);
    row.iterations_per_ray = f.stats.mean_iterations_per_ray();
    row.pure_ms = c.backend == "software" ? pure_ms[k] : 0.0;
    rows.push_back(row);
  }
  progress.finish("tf edits, " + c.name);
  return rows;
}

std::string rows_csv(const std::vector<Row>& rows) {
  std::ostringstream csv;
  char line[400];
  csv << "config,edit,transparent_up_to,latency_ms,cell_distance_ms,frame_ms,pure_ms,"
         "iterations_per_ray,status,identical\n";
  for (const Row& r : rows) {
    std::snprintf(line, sizeof line, "%s,%s,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%d\n", r.config.c_str(),
                  r.label.c_str(), r.transparent_up_to, r.latency_ms, r.cell_distance_ms,
                  r.frame_ms, r.pure_ms, r.iterations_per_ray, r.status.c_str(),
                  r.identical ? 1 : 0);
    csv << line;
  }
  return csv.str();
}

// The report: a row per edit, the accelerator model's DMA per edit (with --hw), and a summary row
// per configuration. Sets *all_identical to whether every frame equalled pure.
std::string rows_markdown(const BenchArgs& a, int size, int threads, const PreparedPhantom& pp,
                          const std::vector<Config>& configs, const std::vector<Row>& rows,
                          const std::vector<double>& pure_ms, bool* all_identical) {
  std::ostringstream md;
  char line[400];
  std::snprintf(line, sizeof line,
                "TF edits at the colon's first view, %dx%d, %s threads, phantom %dx%dx%d, %d "
                "later frame(s) per edit\n\n",
                size, size, threads ? std::to_string(threads).c_str() : "all", pp.volume->dims.x,
                pp.volume->dims.y, pp.volume->dims.z, a.frames);
  md << line;
  md << "| configuration | edit | transparent to HU | to first leap frame ms | of which cell "
        "distance ms | later frame ms | pure frame ms | iterations/ray | leap status | = pure |\n"
        "|---|---|---:|---:|---:|---:|---:|---:|---|---|\n";
  for (const Row& r : rows) {
    std::snprintf(
        line, sizeof line, "| %s | %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %s | %s |\n",
        r.config.c_str(), r.label.c_str(), r.transparent_up_to, r.latency_ms, r.cell_distance_ms,
        r.frame_ms, r.pure_ms, r.iterations_per_ray, r.status.c_str(), r.identical ? "yes" : "NO");
    md << line;
  }
  md << "\n| configuration | median to first leap frame ms | worst ms | median later frame ms | "
        "edits equal to pure |\n|---|---:|---:|---:|---:|\n";
  bool any_device = false;
  for (const Row& r : rows) any_device = any_device || r.dma_bytes >= 0.0;
  if (any_device) {
    md << "\nOn the accelerator model, per edit: bytes DMAed to the device by the edit's first "
          "frame, "
          "and the modelled frame time.\n\n| edit | DMA bytes | modelled frame ms "
          "|\n|---|---:|---:|\n";
    for (const Row& r : rows) {
      if (r.dma_bytes < 0.0) continue;
      std::snprintf(line, sizeof line, "| %s | %.0f | %.3f |\n", r.label.c_str(), r.dma_bytes,
                    r.device_ms);
      md << line;
    }
  }
  *all_identical = true;
  for (const Config& c : configs) {
    std::vector<double> lat, fr;
    int same = 0, n = 0;
    for (const Row& r : rows) {
      if (r.config != c.name) continue;
      lat.push_back(r.latency_ms);
      fr.push_back(r.frame_ms);
      same += r.identical ? 1 : 0;
      ++n;
    }
    *all_identical = *all_identical && same == n;
    std::snprintf(line, sizeof line, "| %s | %.1f | %.1f | %.1f | %d of %d |\n", c.name.c_str(),
                  median(lat), *std::max_element(lat.begin(), lat.end()), median(fr), same, n);
    md << line;
  }
  md << "\nmedian pure frame ms: ";
  std::snprintf(line, sizeof line, "%.1f\n", median(pure_ms));
  md << line;
  return md.str();
}

}  // namespace

int run_bench_tf_edits(const BenchArgs& a) {
  const int size = a.sizes.size() == 1 ? std::stoi(a.sizes[0]) : 512;
  if (size < 16 || size > 4096) throw InputError("--tf-edits: --sizes must be one size, 16..4096");
  if (a.frames < 1 || a.frames > 100) throw InputError("--frames: must be in [1, 100]");
  const int threads = a.threads.size() == 1 ? a.threads[0] : 0;
  const std::vector<Config> configs = edit_configs(a, size, threads);

  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  Progress progress(a.quiet);
  const PreparedPhantom pp = prepare_phantom("colon", a.small, threads, progress);
  const Camera camera = phantom_views("colon", pp.phantom).front().camera;
  const std::vector<Edit> edits = edit_sequence();

  PureFrames pure(pp, camera, edits, threads, progress);
  const std::vector<double>& pure_ms = pure.get("software", size).ms;
  std::vector<Row> rows;
  for (const Config& c : configs) {
    const std::vector<Image>& want =
        pure.get(c.backend == "software" ? "software" : "exact", c.size).images;
    for (Row& r : time_edits(c, pp, camera, edits, want, pure_ms, a.frames, progress))
      rows.push_back(std::move(r));
  }

  bool all_identical = true;
  const std::string md =
      rows_markdown(a, size, threads, pp, configs, rows, pure_ms, &all_identical);
  if (!a.out_dir.empty()) {
    imageio::write_text_file((fs::path(a.out_dir) / "tf_edits.csv").string(), rows_csv(rows));
    imageio::write_text_file((fs::path(a.out_dir) / "tf_edits.md").string(), md);
  }
  outputs.keep();
  std::printf("\n%s", md.c_str());
  if (!all_identical) {
    std::fprintf(stderr, "leapcast: a leap frame differs from pure\n");
    return 1;
  }
  return 0;
}

}  // namespace leapcast::app
