// leapcast bench: the paper's Tables 1-2 (Pure, Z-buffer, New) as measured on this machine, with
// the paper's ray statistics, and optionally the accelerator model's modelled fps at 4, 9 and 16
// pipelines in place of the paper's processors. A benchmark, not a test: it prints figures and
// asserts nothing about time.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "leapcast/accuracy/plot.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/surface.hpp"
#include "mesh_file.hpp"
#include "progress.hpp"
#include "report_table.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

namespace {

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(f >> a >> b >> c)) return "unknown";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", a, b, c);
  return buf;
}

// Pure is plain ray casting, as in the paper: every sample interpolated and classified. The
// software backend's own pure first tests each sample's cell maximum (params "occupancy"), which
// is already a per-cell empty-space test, so it is listed beside it as a stronger baseline.
constexpr int kMethods = 4;
constexpr int kPlain = 0, kPureOcc = 1, kZbuffer = 2, kLeap = 3;
const LeapMode kModes[kMethods] = {LeapMode::kPure, LeapMode::kPure, LeapMode::kZbuffer,
                                   LeapMode::kLossless};
const char* const kNames[kMethods] = {"pure", "pure_occupancy", "zbuffer", "leap"};
const char* const kPaperNames[kMethods] = {"Pure", "Pure + cell test", "Z-buffer", "New"};

// ---- Records: one per measured cell of each table.

// One method at one configuration (phantom, image size, thread count).
struct Cell {
  std::string phantom;
  int size = 0;
  int threads = 0;
  std::string method;
  double median_ms = 0.0;      // whole render() call
  double median_ray_ms = 0.0;  // render() without the Z-buffer's rasterisation
  double median_raster_ms = 0.0;
  double mesh_ms = 0.0;  // Marching Cubes, once per renderer
  double triangles = 0.0;
  double iterations_per_ray = 0.0, samples_per_ray = 0.0, leaps_per_ray = 0.0, empty_vox = 0.0;
  // Throughput per core of ray time: rays and samples per second divided by the thread count.
  double rays_per_s_core() const {
    return double(size) * double(size) / (median_ray_ms / 1e3 * double(threads));
  }
  double samples_per_s_core() const { return rays_per_s_core() * samples_per_ray; }
};

// Every method at one configuration, measured in the same alternating frames.
struct Config {
  Cell m[kMethods];
  const Cell& key() const { return m[kPlain]; }
  double ray_ms(int method) const { return std::max(m[method].median_ray_ms, 1e-9); }
};

// A configuration's ray-time speed-up over the first thread count's.
struct Speedup {
  const Config* base = nullptr;
  const Config* config = nullptr;
  double up(int method) const { return base->m[method].median_ray_ms / config->ray_ms(method); }
};

// How the Z-buffer start compares with pure, over the views of one phantom and size.
struct ZAccuracy {
  std::string phantom;
  int size = 0;
  bool identical = true;   // default margin: every image equal to pure
  size_t diff_pixels = 0;  // default margin: pixels differing from pure
  int max_diff = 0;
  size_t exact_diff_pixels = 0;     // the paper's start at the depth itself
  int exact_max_diff = 0;           // largest channel difference (0..255)
  double exact_psnr_db = INFINITY;  // worst view
  size_t pixels = 0;
};

// One layout's medians in the layout comparison (pure and leap, one phantom, size and thread
// count); ratios to the first layout of the same comparison.
struct LayoutCell {
  std::string phantom;
  int size = 0;
  int threads = 0;
  std::string layout;
  double pure_ms = 0.0, leap_ms = 0.0;
  double pure_ratio = 1.0, leap_ratio = 1.0;
  bool same_image = true;  // both methods' frames equal to the first layout's, every view
};

// The accelerator model at one pipeline count.
struct HwPoint {
  std::string phantom;
  int size = 0;
  std::string method;
  int pipelines = 0;
  double cycles = 0.0, fps = 0.0, frame_ms = 0.0, wall_s = 0.0;
};
constexpr int kHwPipelines[] = {4, 9, 16};
constexpr size_t kHwPoints = std::size(kHwPipelines);

// One phantom, size and method of the accelerator table: its points at every pipeline count.
struct HwRow {
  const HwPoint* p = nullptr;  // kHwPoints in a row
};

struct BenchResults {
  std::vector<Config> configs;  // phantom, size, thread count
  std::vector<ZAccuracy> accuracy;
  std::vector<LayoutCell> layouts;
  std::vector<HwPoint> hw;
  std::vector<std::string> volumes;
};

// ---- Columns: each record type's CSV, Markdown and console output.

std::string text(const char* format, double a, double b, double c = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

const std::vector<Column<Cell>>& cell_columns() {
  static const std::vector<Column<Cell>> c = {
      {"phantom", "data", "", "%s", "", Console::kNo, [](const Cell& r) { return r.phantom; }},
      {"size", "image", "", "%.0f", "", Console::kNo, [](const Cell& r) { return double(r.size); }},
      {"threads", "threads", "", "%.0f", "", Console::kNo,
       [](const Cell& r) { return double(r.threads); }},
      {"method", "method", "", "%s", "", Console::kNo, [](const Cell& r) { return r.method; }},
      {"median_ms", "", "ms", "%.3f", "", Console::kNo, [](const Cell& r) { return r.median_ms; }},
      {"median_ray_ms", "", "ms", "%.3f", "", Console::kNo,
       [](const Cell& r) { return r.median_ray_ms; }},
      {"median_raster_ms", "", "ms", "%.3f", "", Console::kNo,
       [](const Cell& r) { return r.median_raster_ms; }},
      {"mesh_ms", "", "ms", "%.1f", "", Console::kNo, [](const Cell& r) { return r.mesh_ms; }},
      {"triangles", "", "", "%.0f", "", Console::kNo, [](const Cell& r) { return r.triangles; }},
      {"iterations_per_ray", "", "", "%.2f", "", Console::kNo,
       [](const Cell& r) { return r.iterations_per_ray; }},
      {"samples_per_ray", "", "", "%.2f", "", Console::kNo,
       [](const Cell& r) { return r.samples_per_ray; }},
      {"leaps_per_ray", "", "", "%.3f", "", Console::kNo,
       [](const Cell& r) { return r.leaps_per_ray; }},
      {"empty_vox", "", "vox", "%.2f", "", Console::kNo, [](const Cell& r) { return r.empty_vox; }},
      {"rays_per_s_core", "", "", "%.4g", "", Console::kNo,
       [](const Cell& r) { return r.rays_per_s_core(); }},
      {"samples_per_s_core", "", "", "%.4g", "", Console::kNo,
       [](const Cell& r) { return r.samples_per_s_core(); }},
  };
  return c;
}

// The paper's table: ray time per method, their ratios and the ray statistics.
const std::vector<Column<Config>>& config_columns() {
  using C = Config;
  static const std::vector<Column<Config>> c = {
      {"", "data", "", "", "%s", Console::kValue, [](const C& r) { return r.key().phantom; }},
      {"", "image", "", "", "%.0f²", Console::kValue,
       [](const C& r) { return double(r.key().size); }},
      {"", "threads", "thr", "", "%.0f", Console::kValue,
       [](const C& r) { return double(r.key().threads); }},
      {"", "Pure", "ms", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kPlain].median_ray_ms; }},
      {"", "Pure + cell test", "ms", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kPureOcc].median_ray_ms; }},
      {"", "Z-buffer", "ms", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kZbuffer].median_ray_ms; }},
      {"", "New (leap)", "ms", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kLeap].median_ray_ms; }},
      {"", "raster", "ms", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kZbuffer].median_raster_ms; }},
      {"", "New/Z-buffer", "", "", "%.2fx", Console::kLabelled,
       [](const C& r) { return r.m[kLeap].median_ray_ms / r.ray_ms(kZbuffer); }},
      {"", "Pure/New", "", "", "%.2fx", Console::kLabelled,
       [](const C& r) { return r.m[kPlain].median_ray_ms / r.ray_ms(kLeap); }},
      {"", "(Pure + cell test)/New", "", "", "%.2fx", Console::kLabelled,
       [](const C& r) { return r.m[kPureOcc].median_ray_ms / r.ray_ms(kLeap); }},
      {"", "empty vox", "", "", "%.1f", Console::kLabelled,
       [](const C& r) { return r.m[kLeap].empty_vox; }},
      {"", "jumps/ray", "", "", "%.2f", Console::kLabelled,
       [](const C& r) { return r.m[kLeap].leaps_per_ray; }},
      {"", "samples/ray pure, zbuffer, leap", "", "", "%s", Console::kNo,
       [](const C& r) {
         return text("%.0f, %.0f, %.0f", r.m[kPlain].samples_per_ray, r.m[kZbuffer].samples_per_ray,
                     r.m[kLeap].samples_per_ray);
       }},
      {"", "New: rays/s, samples/s per core", "", "", "%s", Console::kLabelled,
       [](const C& r) {
         return text("%.3g, %.3g", r.m[kLeap].rays_per_s_core(), r.m[kLeap].samples_per_s_core());
       }},
  };
  return c;
}

const std::vector<Column<Speedup>>& speedup_columns() {
  using S = Speedup;
  static const std::vector<Column<Speedup>> c = {
      {"", "data", "", "", "%s", Console::kNo, [](const S& r) { return r.config->key().phantom; }},
      {"", "image", "", "", "%.0f²", Console::kNo,
       [](const S& r) { return double(r.config->key().size); }},
      {"", "threads", "", "", "%.0f", Console::kNo,
       [](const S& r) { return double(r.config->key().threads); }},
      {"", "Pure", "", "", "%.2fx", Console::kNo, [](const S& r) { return r.up(kPlain); }},
      {"", "Pure + cell test", "", "", "%.2fx", Console::kNo,
       [](const S& r) { return r.up(kPureOcc); }},
      {"", "Z-buffer", "", "", "%.2fx", Console::kNo, [](const S& r) { return r.up(kZbuffer); }},
      {"", "New (leap)", "", "", "%.2fx", Console::kNo, [](const S& r) { return r.up(kLeap); }},
  };
  return c;
}

const std::vector<Column<Config>>& mesh_columns() {
  using C = Config;
  static const std::vector<Column<Config>> c = {
      {"", "data", "", "", "%s", Console::kNo, [](const C& r) { return r.key().phantom; }},
      {"", "threads", "", "", "%.0f", Console::kNo,
       [](const C& r) { return double(r.key().threads); }},
      {"", "triangles", "", "", "%.0f", Console::kNo,
       [](const C& r) { return r.m[kZbuffer].triangles; }},
      {"", "extraction ms", "", "", "%.1f", Console::kNo,
       [](const C& r) { return r.m[kZbuffer].mesh_ms; }},
  };
  return c;
}

const std::vector<Column<ZAccuracy>>& accuracy_columns() {
  using Z = ZAccuracy;
  static const std::vector<Column<ZAccuracy>> c = {
      {"", "data", "", "", "%s", Console::kNo, [](const Z& r) { return r.phantom; }},
      {"", "image", "", "", "%.0f²", Console::kNo, [](const Z& r) { return double(r.size); }},
      {"", "default start = pure", "", "", "bit-identical|differs", Console::kNo,
       [](const Z& r) { return double(r.identical); }},
      {"", "default: pixels differing, max channel difference", "", "", "%s", Console::kNo,
       [](const Z& r) { return text("%.0f, %.0f", double(r.diff_pixels), r.max_diff); }},
      {"", "paper's start: pixels differing", "", "", "%s", Console::kNo,
       [](const Z& r) {
         return text("%.0f of %.0f", double(r.exact_diff_pixels), double(r.pixels));
       }},
      {"", "max channel difference", "", "", "%.0f", Console::kNo,
       [](const Z& r) { return double(r.exact_max_diff); }},
      {"", "worst PSNR dB", "", "", "%.1f", Console::kNo,
       [](const Z& r) { return r.exact_psnr_db; }},
  };
  return c;
}

const std::vector<Column<LayoutCell>>& layout_columns() {
  using L = LayoutCell;
  static const std::vector<Column<LayoutCell>> c = {
      {"phantom", "data", "", "%s", "%s", Console::kValue, [](const L& r) { return r.phantom; }},
      {"size", "image", "", "%.0f", "%.0f²", Console::kValue,
       [](const L& r) { return double(r.size); }},
      {"threads", "threads", "thr", "%.0f", "%.0f", Console::kValue,
       [](const L& r) { return double(r.threads); }},
      {"layout", "layout", "", "%s", "%s", Console::kValue, [](const L& r) { return r.layout; }},
      {"pure_median_ms", "Pure ms", "", "%.3f", "%.2f", Console::kLabelled,
       [](const L& r) { return r.pure_ms; }},
      {"leap_median_ms", "New (leap) ms", "", "%.3f", "", Console::kNo,
       [](const L& r) { return r.leap_ms; }},
      {"pure_ratio", "ratio", "", "%.4f", "%.3f", Console::kLabelled,
       [](const L& r) { return r.pure_ratio; }},
      {"", "New (leap) ms", "", "", "%.2f", Console::kLabelled,
       [](const L& r) { return r.leap_ms; }},
      {"leap_ratio", "ratio", "", "%.4f", "%.3f", Console::kLabelled,
       [](const L& r) { return r.leap_ratio; }},
      {"same_image", "same image", "", "%.0f", "yes|no", Console::kLabelled,
       [](const L& r) { return double(r.same_image); }},
  };
  return c;
}

const std::vector<Column<HwPoint>>& hw_columns() {
  using H = HwPoint;
  static const std::vector<Column<HwPoint>> c = {
      {"phantom", "data", "", "%s", "%s", Console::kValue, [](const H& r) { return r.phantom; }},
      {"size", "image", "", "%.0f", "%.0f²", Console::kValue,
       [](const H& r) { return double(r.size); }},
      {"method", "method", "", "%s", "systemc %s", Console::kValue,
       [](const H& r) { return r.method; }},
      {"pipelines", "pipelines", "pipelines", "%.0f", "%.0f", Console::kValue,
       [](const H& r) { return double(r.pipelines); }},
      {"cycles", "cycles", "", "%.0f", "%.0f", Console::kLabelled,
       [](const H& r) { return r.cycles; }},
      {"fps_modelled", "fps modelled", "", "%.3f", "%.1f", Console::kLabelled,
       [](const H& r) { return r.fps; }},
      {"frame_ms_modelled", "frame modelled", "ms", "%.4f", "", Console::kNo,
       [](const H& r) { return r.frame_ms; }},
      {"sim_wall_s", "simulated in", "s", "%.2f", "%.1f", Console::kLabelled,
       [](const H& r) { return r.wall_s; }},
  };
  return c;
}

// The accelerator table: modelled fps by pipeline count, standing in for the paper's processors.
std::vector<Column<HwRow>> hw_row_columns() {
  std::vector<Column<HwRow>> c = {
      {"", "data", "", "", "%s", Console::kNo, [](const HwRow& r) { return r.p[0].phantom; }},
      {"", "image", "", "", "%.0f²", Console::kNo,
       [](const HwRow& r) { return double(r.p[0].size); }},
      {"", "method", "", "", "%s", Console::kNo, [](const HwRow& r) { return r.p[0].method; }},
  };
  static const std::string names[kHwPoints] = {std::to_string(kHwPipelines[0]),
                                               std::to_string(kHwPipelines[1]),
                                               std::to_string(kHwPipelines[2])};
  for (size_t k = 0; k < kHwPoints; ++k) {
    c.push_back({"", names[k].c_str(), "", "", "%.1f", Console::kNo,
                 [k](const HwRow& r) { return r.p[k].fps; }});
  }
  return c;
}

// A --layouts name as software params: "rows", or "bricksN" for bricks of N cells per edge (the
// backend checks N and names the sizes it takes).
std::map<std::string, std::string> layout_params(const std::string& name) {
  if (name == "rows") return {{"layout", "rows"}};
  if (name.rfind("bricks", 0) == 0 && name.size() > 6) {
    return {{"layout", "bricks"}, {"brick", name.substr(6)}};
  }
  throw InputError("--layouts: unknown layout '" + name +
                   "' (valid: rows, or bricksN for bricks of N cells per edge)");
}

void compare(const Image& a, const Image& b, size_t* diff_pixels, int* max_diff) {
  for (size_t p = 0; p + 3 < a.rgba.size(); p += 4) {
    int d = 0;
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c])));
    if (d > 0) ++*diff_pixels;
    *max_diff = std::max(*max_diff, d);
  }
}

// The surface the Z-buffer method starts from, shaded with the headlight (the paper's Fig. 2a/3a),
// beside the volume rendering of the same view.
void write_surface_images(const std::string& dir, const std::string& kind, const Volume& volume,
                          const Camera& camera, int size, bool write_mesh) {
  const TransferFunction tf = transfer_function_preset("wall");
  const int tmax = tf.transparent_up_to() - Volume::kMinHu;
  const SurfaceMesh mesh = extract_surface(volume, double(tmax) + 0.5);
  const DepthImage depth = rasterise_depth(mesh, camera, size, size);
  // The TF's colour where the wall is opaque.
  const TfPoint wall = tf.points().back();
  const float rgb[3] = {float(wall.r), float(wall.g), float(wall.b)};
  imageio::write_image(shade_surface(mesh, depth, camera, Lighting{}, rgb),
                       (fs::path(dir) / (kind + "_surface.png")).string());
  if (write_mesh) {
    imageio::write_text_file((fs::path(dir) / (kind + "_mesh.ply")).string(), mesh_ply(mesh));
  }
}

RendererOptions zbuffer_options(const BenchArgs& a) {
  RendererOptions ro = renderer_options(0, a.params);
  if (!a.zbuffer_margin.empty()) ro.params["zbuffer_margin"] = a.zbuffer_margin;
  if (!a.zbuffer_dilate.empty()) ro.params["zbuffer_dilate"] = a.zbuffer_dilate;
  return ro;
}

// A renderer with the bench's scene loaded: the phantom, its Ds, the TF and default lighting.
std::unique_ptr<Renderer> scene_renderer(const std::string& backend, const RendererOptions& ro,
                                         const std::shared_ptr<const Volume>& volume,
                                         const std::shared_ptr<const DistanceField>& field,
                                         const TransferFunction& tf) {
  auto r = make_renderer(backend, ro);
  r->set_volume(volume);
  r->set_distance_field(field);
  r->set_transfer_function(tf);
  r->set_lighting(Lighting{});
  return r;
}

// The same options for the paper's plain Pure: no per-cell test before each sample.
RendererOptions plain_options(RendererOptions ro) {
  ro.params["occupancy"] = "off";
  return ro;
}

// ---- Measurement.

// The parsed and checked options: everything is refused before any phantom is built.
struct BenchPlan {
  std::vector<int> sizes, hw_sizes, threads;
};

BenchPlan check_args(const BenchArgs& a) {
  if (a.frames < 1 || a.frames > 1000) throw InputError("--frames: must be in [1, 1000]");
  BenchPlan plan;
  for (const std::string& s : a.sizes) {
    plan.sizes.push_back(parse_dims(s + "x" + s, 2, "--sizes")[0]);
  }
  for (const std::string& s : a.hw_sizes) {
    plan.hw_sizes.push_back(parse_dims(s + "x" + s, 2, "--hw-sizes")[0]);
  }
  plan.threads = a.threads;
  for (int t : plan.threads) {
    if (t < 1 || t > 256) throw InputError("--threads: each value must be in [1, 256]");
  }
  if (!a.backend.empty() && a.backend != "software") {
    throw InputError(
        "--backend: the bench compares pure, zbuffer and leap, and only the "
        "software backend implements zbuffer");
  }
  const std::vector<std::string> backends = renderer_names();
  if (a.hw && std::find(backends.begin(), backends.end(), "systemc") == backends.end()) {
    throw InputError("--hw: this build has no systemc backend (configure with LEAPCAST_WITH_HW)");
  }
  const auto given = renderer_options(0, a.params).params;
  if (given.count("occupancy")) {
    throw InputError(
        "--param occupancy: the bench times pure both with and without the cell test itself");
  }
  if (!a.layouts.empty() && (given.count("layout") || given.count("brick"))) {
    throw InputError("--layouts: set the layouts there, not with --param layout or brick");
  }
  for (const std::string& name : a.layouts) {
    RendererOptions ro;
    ro.params = layout_params(name);
    try {
      make_renderer("software", ro);  // a bad brick size fails here, before any timing
    } catch (const InputError& e) {
      throw InputError("--layouts: " + name + ": " + e.what());
    }
  }
  return plan;
}

// The inputs every measurement of one phantom shares.
struct BenchScene {
  std::string kind;
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  std::vector<NamedView> views;
  TransferFunction tf;
};

std::unique_ptr<Renderer> scene_renderer(const BenchScene& s, const std::string& backend,
                                         const RendererOptions& ro) {
  return scene_renderer(backend, ro, s.volume, s.field, s.tf);
}

// Image agreement of the Z-buffer start with pure over every view (not timed). With
// `images_dir` the first view's pure and Z-buffer frames and its surface are written there.
ZAccuracy zbuffer_accuracy(const BenchArgs& a, const BenchScene& s, int size,
                           const std::string& images_dir) {
  RendererOptions plain = zbuffer_options(a), exact;
  exact.params["zbuffer_exact"] = "1";
  auto rp = scene_renderer(s, "software", plain);
  auto re = scene_renderer(s, "software", exact);
  ZAccuracy acc;
  acc.phantom = s.kind;
  acc.size = size;
  for (const NamedView& v : s.views) {
    Effects e;
    e.leap = LeapMode::kPure;
    rp->set_effects(e);
    const Frame pure = rp->render(v.camera, size, size);
    e.leap = LeapMode::kZbuffer;
    rp->set_effects(e);
    re->set_effects(e);
    const Frame z = rp->render(v.camera, size, size);
    const Frame ze = re->render(v.camera, size, size);
    acc.identical = acc.identical && z.image.rgba == pure.image.rgba;
    compare(pure.image, z.image, &acc.diff_pixels, &acc.max_diff);
    compare(pure.image, ze.image, &acc.exact_diff_pixels, &acc.exact_max_diff);
    acc.exact_psnr_db = std::min(acc.exact_psnr_db, psnr_rgb(pure.image, ze.image));
    acc.pixels += size_t(size) * size_t(size);
    if (!images_dir.empty() && &v == &s.views.front()) {
      const fs::path dir(images_dir);
      imageio::write_image(pure.image, (dir / (s.kind + "_pure.png")).string());
      imageio::write_image(z.image, (dir / (s.kind + "_zbuffer.png")).string());
      write_surface_images(images_dir, s.kind, *s.volume, v.camera, size, a.mesh);
    }
  }
  return acc;
}

double counter(const Frame& fr, const char* name) {
  const auto it = fr.stats.counters.find(name);
  return it == fr.stats.counters.end() ? 0.0 : it->second;
}

// The ray statistics of one round of frames, summed.
void add_rays(FrameStats* total, const FrameStats& f) {
  total->rays += f.rays;
  total->iterations += f.iterations;
  total->samples += f.samples;
  total->leaps += f.leaps;
  total->rays_hit += f.rays_hit;
  total->empty_vox_sum += f.empty_vox_sum;
}

// One method's frames at one thread count.
struct Timing {
  std::vector<double> ms, ray_ms, raster_ms;
  FrameStats total;  // the first timed round
  double mesh_ms = 0.0, triangles = 0.0;
};

Cell make_cell(const BenchScene& s, int size, int threads, int m, const Timing& tm) {
  Cell c;
  c.phantom = s.kind;
  c.size = size;
  c.threads = threads;
  c.method = kNames[m];
  // One view's frames are comparable with each other; the median over all views' frames is the
  // figure per frame.
  c.median_ms = median(tm.ms);
  c.median_ray_ms = median(tm.ray_ms);
  c.median_raster_ms = median(tm.raster_ms);
  if (kModes[m] == LeapMode::kZbuffer) {
    c.mesh_ms = tm.mesh_ms;
    c.triangles = tm.triangles;
  }
  c.iterations_per_ray = tm.total.mean_iterations_per_ray();
  c.samples_per_ray = tm.total.rays ? double(tm.total.samples) / double(tm.total.rays) : 0;
  c.leaps_per_ray = tm.total.mean_leaps_per_ray();
  c.empty_vox = tm.total.mean_empty_vox();
  return c;
}

// Times every method at every thread count: one renderer pair per thread count, all of them
// alternating frame by frame with the methods, so that the 1 -> 2 thread ratio is measured under
// the same machine noise too. One untimed round first builds each method's derived state (LUT,
// padded Ds, the surface). Returns one Config per thread count.
std::vector<Config> time_methods(const BenchArgs& a, const BenchScene& s, int size,
                                 const std::vector<int>& threads) {
  const size_t nt = threads.size();
  std::vector<std::unique_ptr<Renderer>> rs(nt), rs_plain(nt);
  for (size_t ti = 0; ti < nt; ++ti) {
    RendererOptions ro = zbuffer_options(a);
    ro.threads = threads[ti];
    rs[ti] = scene_renderer(s, "software", ro);
    rs_plain[ti] = scene_renderer(s, "software", plain_options(ro));
  }
  std::vector<std::array<Timing, kMethods>> timing(nt);
  for (int f = -1; f < a.frames; ++f) {
    for (const NamedView& v : s.views) {
      for (size_t ti = 0; ti < nt; ++ti) {
        for (int m = 0; m < kMethods; ++m) {
          Timing& tm = timing[ti][size_t(m)];
          Effects e;
          e.leap = kModes[m];
          Renderer* rm = m == kPlain ? rs_plain[ti].get() : rs[ti].get();
          rm->set_effects(e);
          const Frame fr = rm->render(v.camera, size, size);
          const double zmesh = counter(fr, "zbuffer_mesh_ms"),
                       zraster = counter(fr, "zbuffer_raster_ms");
          if (f < 0) {
            if (zmesh > 0.0) tm.mesh_ms = zmesh;
            continue;
          }
          tm.ms.push_back(fr.stats.ms);
          tm.ray_ms.push_back(fr.stats.ms - zmesh - zraster);
          tm.raster_ms.push_back(zraster);
          if (kModes[m] == LeapMode::kZbuffer) tm.triangles = counter(fr, "zbuffer_triangles");
          if (f == 0) add_rays(&tm.total, fr.stats);
        }
      }
    }
  }
  std::vector<Config> out(nt);
  for (size_t ti = 0; ti < nt; ++ti) {
    for (int m = 0; m < kMethods; ++m) {
      out[ti].m[m] = make_cell(s, size, threads[ti], m, timing[ti][size_t(m)]);
    }
  }
  return out;
}

// Times pure (plain, the most memory traffic) and leap in every --layouts layout: one renderer
// per layout and method, all frames alternating so that machine noise hits every layout alike.
// Returns one LayoutCell per layout; the first layout is the reference for images and ratios.
std::vector<LayoutCell> time_layouts(const BenchArgs& a, const BenchScene& s, int size,
                                     int threads) {
  const size_t n = a.layouts.size();
  std::vector<std::unique_ptr<Renderer>> pure(n), leap(n);
  for (size_t k = 0; k < n; ++k) {
    RendererOptions ro = renderer_options(threads, a.params);
    for (const auto& [key, value] : layout_params(a.layouts[k])) ro.params[key] = value;
    pure[k] = scene_renderer(s, "software", plain_options(ro));
    leap[k] = scene_renderer(s, "software", ro);
    Effects e;
    e.leap = LeapMode::kPure;
    pure[k]->set_effects(e);
    e.leap = LeapMode::kLossless;
    leap[k]->set_effects(e);
  }
  std::vector<std::vector<double>> pure_ms(n), leap_ms(n);
  std::vector<LayoutCell> cells(n);
  for (int f = -1; f < a.frames; ++f) {
    for (const NamedView& v : s.views) {
      Image ref_pure, ref_leap;
      for (size_t k = 0; k < n; ++k) {
        const Frame fp = pure[k]->render(v.camera, size, size);
        const Frame fl = leap[k]->render(v.camera, size, size);
        if (k == 0) {
          ref_pure = fp.image;
          ref_leap = fl.image;
        } else if (fp.image.rgba != ref_pure.rgba || fl.image.rgba != ref_leap.rgba) {
          cells[k].same_image = false;
        }
        if (f < 0) continue;  // builds the LUT, padded Ds and cell distance
        pure_ms[k].push_back(fp.stats.ms);
        leap_ms[k].push_back(fl.stats.ms);
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    LayoutCell& c = cells[k];
    c.phantom = s.kind;
    c.size = size;
    c.threads = threads;
    c.layout = a.layouts[k];
    c.pure_ms = median(pure_ms[k]);
    c.leap_ms = median(leap_ms[k]);
    c.pure_ratio = c.pure_ms / std::max(cells[0].pure_ms, 1e-9);
    c.leap_ratio = c.leap_ms / std::max(cells[0].leap_ms, 1e-9);
  }
  return cells;
}

// The accelerator model at each pipeline count, plain Pure and leap. Cycles are deterministic:
// one frame per point, first view only.
std::vector<HwPoint> model_hw(const BenchScene& s, int size) {
  std::vector<HwPoint> out;
  for (int m : {kPlain, kLeap}) {
    for (int pipes : kHwPipelines) {
      RendererOptions ro;
      ro.params["pipelines"] = std::to_string(pipes);
      auto r = scene_renderer(s, "systemc", ro);
      Effects e;
      e.leap = kModes[m];
      r->set_effects(e);
      const Frame fr = r->render(s.views.front().camera, size, size);
      HwPoint h;
      h.phantom = s.kind;
      h.size = size;
      h.method = kNames[m];
      h.pipelines = pipes;
      h.cycles = counter(fr, "cycles");
      h.fps = counter(fr, "fps_modelled");
      h.frame_ms = counter(fr, "frame_time_ms");
      h.wall_s = fr.stats.ms / 1000.0;
      out.push_back(h);
      std::printf("%s\n", console_line(hw_columns(), h).c_str());
      std::fflush(stdout);
    }
  }
  return out;
}

BenchResults measure(const BenchArgs& a, const BenchPlan& plan, Progress& progress) {
  BenchResults res;
  for (const std::string& kind : a.phantoms) {
    const PreparedPhantom pp = prepare_phantom(kind, a.small, 0, progress);
    const BenchScene s{kind, pp.volume, pp.field, phantom_views(kind, pp.phantom),
                       transfer_function_preset("wall")};
    const glm::ivec3 d = s.volume->dims;
    res.volumes.push_back(kind + " " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" +
                          std::to_string(d.z));
    for (int size : plan.sizes) {
      res.accuracy.push_back(
          zbuffer_accuracy(a, s, size, size == plan.sizes.back() ? a.out_dir : std::string()));
      const std::vector<Config> configs = time_methods(a, s, size, plan.threads);
      for (const Config& c : configs) {
        res.configs.push_back(c);
        std::printf("%s\n", console_line(config_columns(), c).c_str());
        std::fflush(stdout);
        if (a.layouts.empty()) continue;
        for (const LayoutCell& l : time_layouts(a, s, size, c.key().threads)) {
          res.layouts.push_back(l);
          std::printf("%s\n", console_line(layout_columns(), l).c_str());
        }
        std::fflush(stdout);
      }
    }
    if (a.hw) {
      for (int size : plan.hw_sizes) {
        for (const HwPoint& h : model_hw(s, size)) res.hw.push_back(h);
      }
    }
  }
  return res;
}

// ---- Reports.

std::string markdown_report(const BenchArgs& a, const BenchPlan& plan, const BenchResults& res,
                            const std::string& load_before, const std::string& load_after) {
  std::ostringstream md;
  md << "Load average (1, 5, 15 min) before: " << load_before << "; after: " << load_after << ". "
     << a.frames << " timed frames per view and method, methods alternating; medians.\n\n"
     << "Volumes: ";
  for (size_t i = 0; i < res.volumes.size(); ++i) md << (i ? ", " : "") << res.volumes[i];
  md << ".\n\nRay time in ms per frame (Z-buffer without its rasterisation, which is listed "
        "separately, as the paper's table leaves out its surface rendering).\n\n"
     << "Pure is plain ray casting, as in the paper (every sample interpolated and classified); "
        "Pure + cell test is the software backend's default pure, which first tests each "
        "sample's cell maximum and so already skips empty cells one sample at a time.\n\n"
     << markdown_table(config_columns(), res.configs);
  if (plan.threads.size() > 1) {
    // Configs run phantom, size, thread count; the thread counts alternated frame by frame.
    std::vector<Speedup> ups;
    const size_t nt = plan.threads.size();
    for (size_t i = 0; i + nt <= res.configs.size(); i += nt) {
      for (size_t ti = 1; ti < nt; ++ti) ups.push_back({&res.configs[i], &res.configs[i + ti]});
    }
    md << "\nSpeed-up over " << plan.threads.front()
       << " thread(s), ray time (thread counts alternating frame by frame):\n\n"
       << markdown_table(speedup_columns(), ups);
  }
  std::vector<Config> first_size;
  for (const Config& c : res.configs) {
    if (c.key().size == plan.sizes.front()) first_size.push_back(c);
  }
  md << "\nSurface extraction (Marching Cubes at the TF's transparency threshold):\n\n"
     << markdown_table(mesh_columns(), first_size);
  const int dilate = a.zbuffer_dilate.empty() ? 2 : std::atoi(a.zbuffer_dilate.c_str());
  const std::string margin =
      a.zbuffer_margin.empty() ? "one cell diagonal" : a.zbuffer_margin + " mm";
  md << "\nZ-buffer images against pure (all views): the start used above (" << margin
     << " before the nearest depth of " << 2 * dilate + 1 << "x" << 2 * dilate + 1
     << " pixels) and the paper's start at the depth itself:\n\n"
     << markdown_table(accuracy_columns(), res.accuracy);
  if (!res.layouts.empty()) {
    md << "\nMemory layout of the padded grids (volume records, cell grids and Ds), pure and leap "
          "frames alternating over the layouts; ratio to the first layout:\n\n"
       << markdown_table(layout_columns(), res.layouts);
  }
  if (!res.hw.empty()) {
    std::vector<HwRow> rows;
    for (size_t i = 0; i + kHwPoints <= res.hw.size(); i += kHwPoints) rows.push_back({&res.hw[i]});
    md << "\nAccelerator model (systemc backend), modelled fps by pipelines, standing in for the "
          "paper's processors (first view):\n\n"
       << markdown_table(hw_row_columns(), rows);
  }
  return md.str();
}

// Each configuration (phantom, size, threads) is one point per method at (Pure's ray time, the
// method's ray time): points under the diagonal are faster than Pure.
Image plot_times(const std::vector<Config>& configs, const std::vector<std::string>& phantoms) {
  std::vector<accuracy::PlotPoint> pts;
  std::vector<std::string> legend;
  double hi = 0.0;
  for (const std::string& p : phantoms) {
    for (int m = 1; m < kMethods; ++m) legend.push_back(p + " " + kPaperNames[m]);
  }
  for (const Config& c : configs) {
    const int p =
        int(std::find(phantoms.begin(), phantoms.end(), c.key().phantom) - phantoms.begin());
    for (int m = 1; m < kMethods; ++m) {
      pts.push_back({c.key().median_ray_ms, c.m[m].median_ray_ms, p * (kMethods - 1) + m - 1,
                     c.key().threads > 1});
      hi = std::max(hi, c.key().median_ray_ms);
    }
  }
  accuracy::PlotSpec spec;
  spec.width = 900;
  spec.height = 540;
  spec.log_x = false;
  spec.x_min = 0.0;
  spec.x_max = hi * 1.05;
  spec.y_min = 0.0;
  spec.y_max = hi * 1.05;
  spec.line = {{0.0, 0.0, 0, false}, {hi, hi, 0, false}};
  spec.line_label = "as fast as Pure";
  spec.title = "leapcast bench: ray time per frame against Pure";
  spec.x_label = "Pure ray time ms";
  spec.y_label = "method ray time ms";
  spec.legend = legend;
  spec.marker_shapes = true;
  spec.outline_label = "2 threads";
  return accuracy::plot(pts, spec);
}

void write_reports(const BenchArgs& a, const BenchResults& res, const std::string& md) {
  const fs::path dir(a.out_dir);
  std::vector<Cell> cells;
  for (const Config& c : res.configs) cells.insert(cells.end(), std::begin(c.m), std::end(c.m));
  imageio::write_text_file((dir / "bench.csv").string(), csv_table(cell_columns(), cells));
  imageio::write_text_file((dir / "bench.md").string(), md);
  if (!res.hw.empty()) {
    imageio::write_text_file((dir / "bench_hw.csv").string(), csv_table(hw_columns(), res.hw));
  }
  if (!res.layouts.empty()) {
    imageio::write_text_file((dir / "bench_layout.csv").string(),
                             csv_table(layout_columns(), res.layouts));
  }
  imageio::write_image(plot_times(res.configs, a.phantoms), (dir / "bench.png").string());
}

}  // namespace

int run_bench(const BenchArgs& a) {
  const BenchPlan plan = check_args(a);
  // A bench that fails keeps the files it wrote, but not a folder it created and left empty.
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  const std::string load_before = load_average();
  Progress progress(a.quiet);
  const BenchResults res = measure(a, plan, progress);
  const std::string md = markdown_report(a, plan, res, load_before, load_average());
  if (!a.out_dir.empty()) write_reports(a, res, md);
  outputs.keep();
  std::printf("\n%s", md.c_str());
  return 0;
}

}  // namespace leapcast::app
