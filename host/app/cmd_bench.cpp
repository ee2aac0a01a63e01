// leapcast bench: the paper's Tables 1-2 (Pure, Z-buffer, New) as measured on this machine, with
// the paper's ray statistics, and optionally the accelerator model's modelled fps at 4, 9 and 16
// pipelines in place of the paper's processors. A benchmark, not a test: it prints figures and
// asserts nothing about time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// How the Z-buffer start compares with pure, over the views of one phantom and size.
struct ZAccuracy {
  bool identical = true;   // default margin: every image equal to pure
  size_t diff_pixels = 0;  // default margin: pixels differing from pure
  int max_diff = 0;
  size_t exact_diff_pixels = 0;     // the paper's start at the depth itself
  int exact_max_diff = 0;           // largest channel difference (0..255)
  double exact_psnr_db = INFINITY;  // worst view
  size_t pixels = 0;
};

struct HwPoint {
  std::string phantom;
  int size = 0;
  std::string method;
  int pipelines = 0;
  double cycles = 0.0, fps = 0.0, frame_ms = 0.0, wall_s = 0.0;
};

// One layout's medians in the layout comparison (pure and leap, one phantom, size and thread
// count).
struct LayoutCell {
  std::string phantom;
  int size = 0;
  int threads = 0;
  std::string layout;
  double pure_ms = 0.0, leap_ms = 0.0;
  bool same_image = true;  // both methods' frames equal to the first layout's, every view
};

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

// Times pure (plain, the most memory traffic) and leap in every --layouts layout: one renderer
// per layout and method, all frames alternating so that machine noise hits every layout alike.
// Appends one LayoutCell per layout; the first layout is the reference for images and ratios.
void time_layouts(const BenchArgs& a, const std::string& kind,
                  const std::shared_ptr<const Volume>& volume,
                  const std::shared_ptr<const DistanceField>& field,
                  const std::vector<NamedView>& views, int size, int threads,
                  const TransferFunction& tf, std::vector<LayoutCell>* out) {
  const size_t n = a.layouts.size();
  std::vector<std::unique_ptr<Renderer>> pure(n), leap(n);
  for (size_t k = 0; k < n; ++k) {
    RendererOptions ro = renderer_options(threads, a.params);
    for (const auto& [key, value] : layout_params(a.layouts[k])) ro.params[key] = value;
    pure[k] = scene_renderer("software", plain_options(ro), volume, field, tf);
    leap[k] = scene_renderer("software", ro, volume, field, tf);
    Effects e;
    e.leap = LeapMode::kPure;
    pure[k]->set_effects(e);
    e.leap = LeapMode::kLossless;
    leap[k]->set_effects(e);
  }
  std::vector<std::vector<double>> pure_ms(n), leap_ms(n);
  std::vector<LayoutCell> cells(n);
  for (int f = -1; f < a.frames; ++f) {
    for (const NamedView& v : views) {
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
    c.phantom = kind;
    c.size = size;
    c.threads = threads;
    c.layout = a.layouts[k];
    c.pure_ms = median(pure_ms[k]);
    c.leap_ms = median(leap_ms[k]);
    std::printf("%-6s %4d^2 %d thr  layout %-8s  pure %8.2f ms (%.3fx)  leap %8.2f ms (%.3fx)%s\n",
                kind.c_str(), size, threads, c.layout.c_str(), c.pure_ms,
                c.pure_ms / std::max(cells[0].pure_ms, 1e-9), c.leap_ms,
                c.leap_ms / std::max(cells[0].leap_ms, 1e-9),
                c.same_image ? "" : "  IMAGE DIFFERS");
    out->push_back(c);
  }
  std::fflush(stdout);
}

// Each configuration (phantom, size, threads) is one point per method at (Pure's ray time, the
// method's ray time): points under the diagonal are faster than Pure.
Image plot_times(const std::vector<Cell>& cells, const std::vector<std::string>& phantoms) {
  std::vector<accuracy::PlotPoint> pts;
  std::vector<std::string> legend;
  double hi = 0.0;
  for (size_t p = 0; p < phantoms.size(); ++p) {
    for (int m = 1; m < kMethods; ++m) {
      legend.push_back(phantoms[p] + " " + kPaperNames[m]);
    }
  }
  for (size_t i = 0; i + kMethods - 1 < cells.size(); i += kMethods) {
    const size_t p =
        size_t(std::find(phantoms.begin(), phantoms.end(), cells[i].phantom) - phantoms.begin());
    for (int m = 1; m < kMethods; ++m) {
      const Cell& c = cells[i + size_t(m)];
      pts.push_back({cells[i].median_ray_ms, c.median_ray_ms, int(p) * (kMethods - 1) + m - 1,
                     c.threads > 1});
      hi = std::max(hi, cells[i].median_ray_ms);
    }
  }
  accuracy::PlotSpec spec;
  spec.width = 900;
  spec.height = 540;
  spec.log_x = false;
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

}  // namespace

int run_bench(const BenchArgs& a) {
  if (a.frames < 1 || a.frames > 1000) throw InputError("--frames: must be in [1, 1000]");
  std::vector<int> sizes, hw_sizes, threads;
  for (const std::string& s : a.sizes) sizes.push_back(parse_dims(s + "x" + s, 2, "--sizes")[0]);
  for (const std::string& s : a.hw_sizes) {
    hw_sizes.push_back(parse_dims(s + "x" + s, 2, "--hw-sizes")[0]);
  }
  threads = a.threads;
  for (int t : threads) {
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
  if (renderer_options(0, a.params).params.count("occupancy")) {
    throw InputError(
        "--param occupancy: the bench times pure both with and without the cell test itself");
  }
  const auto given = renderer_options(0, a.params).params;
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
  // A bench that fails keeps the files it wrote, but not a folder it created and left empty.
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  const std::string load_before = load_average();
  Progress progress(a.quiet);
  std::vector<Cell> cells;
  std::vector<std::pair<std::string, int>> acc_keys;
  std::vector<ZAccuracy> accs;
  std::vector<HwPoint> hw;
  std::vector<LayoutCell> layout_cells;
  std::vector<std::string> volumes;
  const TransferFunction tf = transfer_function_preset("wall");

  for (const std::string& kind : a.phantoms) {
    const PreparedPhantom pp = prepare_phantom(kind, a.small, 0, progress);
    const std::shared_ptr<const Volume>& volume = pp.volume;
    const std::shared_ptr<const DistanceField>& field = pp.field;
    const std::vector<NamedView> views = phantom_views(kind, pp.phantom);
    volumes.push_back(kind + " " + std::to_string(volume->dims.x) + "x" +
                      std::to_string(volume->dims.y) + "x" + std::to_string(volume->dims.z));

    for (int size : sizes) {
      // Image agreement of the Z-buffer start with pure (not timed).
      {
        RendererOptions plain = zbuffer_options(a), exact;
        exact.params["zbuffer_exact"] = "1";
        auto rp = scene_renderer("software", plain, volume, field, tf);
        auto re = scene_renderer("software", exact, volume, field, tf);
        ZAccuracy acc;
        for (const NamedView& v : views) {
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
          if (!a.out_dir.empty() && &v == &views.front() && size == sizes.back()) {
            imageio::write_image(pure.image, (fs::path(a.out_dir) / (kind + "_pure.png")).string());
            imageio::write_image(z.image, (fs::path(a.out_dir) / (kind + "_zbuffer.png")).string());
            write_surface_images(a.out_dir, kind, *volume, v.camera, size, a.mesh);
          }
        }
        acc_keys.emplace_back(kind, size);
        accs.push_back(acc);
      }

      // One renderer pair per thread count, all of them alternating frame by frame with the
      // methods, so that the 1 -> 2 thread ratio is measured under the same machine noise too.
      const size_t nt = threads.size();
      std::vector<std::unique_ptr<Renderer>> rs(nt), rs_plain(nt);
      for (size_t ti = 0; ti < nt; ++ti) {
        RendererOptions ro = zbuffer_options(a);
        ro.threads = threads[ti];
        rs[ti] = scene_renderer("software", ro, volume, field, tf);
        rs_plain[ti] = scene_renderer("software", plain_options(ro), volume, field, tf);
      }
      struct Timing {
        std::vector<double> ms[kMethods], ray_ms[kMethods], raster_ms[kMethods];
        FrameStats total[kMethods];
        double mesh_ms = 0.0, triangles = 0.0;
      };
      std::vector<Timing> timing(nt);
      // One untimed round builds each method's derived state (LUT, padded Ds, the surface),
      // then the methods alternate frame by frame so that machine noise hits all alike.
      for (int f = -1; f < a.frames; ++f) {
        for (const NamedView& v : views) {
          for (size_t ti = 0; ti < nt; ++ti) {
            Timing& tm = timing[ti];
            for (int m = 0; m < kMethods; ++m) {
              Effects e;
              e.leap = kModes[m];
              Renderer* rm = m == kPlain ? rs_plain[ti].get() : rs[ti].get();
              rm->set_effects(e);
              const Frame fr = rm->render(v.camera, size, size);
              const auto counter = [&](const char* name) {
                const auto it = fr.stats.counters.find(name);
                return it == fr.stats.counters.end() ? 0.0 : it->second;
              };
              if (f < 0) {
                if (counter("zbuffer_mesh_ms") > 0.0) tm.mesh_ms = counter("zbuffer_mesh_ms");
                continue;
              }
              const double zmesh = counter("zbuffer_mesh_ms"),
                           zraster = counter("zbuffer_raster_ms");
              tm.ms[m].push_back(fr.stats.ms);
              tm.ray_ms[m].push_back(fr.stats.ms - zmesh - zraster);
              tm.raster_ms[m].push_back(zraster);
              if (kModes[m] == LeapMode::kZbuffer) tm.triangles = counter("zbuffer_triangles");
              if (f == 0) {
                tm.total[m].rays += fr.stats.rays;
                tm.total[m].iterations += fr.stats.iterations;
                tm.total[m].samples += fr.stats.samples;
                tm.total[m].leaps += fr.stats.leaps;
                tm.total[m].rays_hit += fr.stats.rays_hit;
                tm.total[m].empty_vox_sum += fr.stats.empty_vox_sum;
              }
            }
          }
        }
      }
      rs.clear();
      rs_plain.clear();
      for (size_t ti = 0; ti < nt; ++ti) {
        const int t = threads[ti];
        const Timing& tm = timing[ti];
        for (int m = 0; m < kMethods; ++m) {
          Cell c;
          c.phantom = kind;
          c.size = size;
          c.threads = t;
          c.method = kNames[m];
          // One view's frames are comparable with each other; the median over all views' frames
          // is the figure per frame.
          c.median_ms = median(tm.ms[m]);
          c.median_ray_ms = median(tm.ray_ms[m]);
          c.median_raster_ms = median(tm.raster_ms[m]);
          if (kModes[m] == LeapMode::kZbuffer) {
            c.mesh_ms = tm.mesh_ms;
            c.triangles = tm.triangles;
          }
          c.iterations_per_ray = tm.total[m].mean_iterations_per_ray();
          c.samples_per_ray =
              tm.total[m].rays ? double(tm.total[m].samples) / double(tm.total[m].rays) : 0;
          c.leaps_per_ray = tm.total[m].mean_leaps_per_ray();
          c.empty_vox = tm.total[m].mean_empty_vox();
          cells.push_back(c);
        }
        const Cell* c4 = &cells[cells.size() - kMethods];
        const double leap_ms = std::max(c4[kLeap].median_ray_ms, 1e-9);
        std::printf(
            "%-6s %4d^2 %d thr  pure %8.2f  pure+cell %8.2f  zbuffer %8.2f (+%.2f raster)  "
            "leap %8.2f ms  pure/leap %.2fx  pure+cell/leap %.2fx  leap/zbuffer %.2fx  "
            "jumps/ray %.2f  empty %.1f vox  leap %.3g rays/s, %.3g samples/s per core\n",
            kind.c_str(), size, t, c4[kPlain].median_ray_ms, c4[kPureOcc].median_ray_ms,
            c4[kZbuffer].median_ray_ms, c4[kZbuffer].median_raster_ms, c4[kLeap].median_ray_ms,
            c4[kPlain].median_ray_ms / leap_ms, c4[kPureOcc].median_ray_ms / leap_ms,
            leap_ms / std::max(c4[kZbuffer].median_ray_ms, 1e-9), c4[kLeap].leaps_per_ray,
            c4[kLeap].empty_vox, c4[kLeap].rays_per_s_core(), c4[kLeap].samples_per_s_core());
        std::fflush(stdout);
        if (!a.layouts.empty()) {
          time_layouts(a, kind, volume, field, views, size, t, tf, &layout_cells);
        }
      }
    }

    if (a.hw) {
      // Cycles are deterministic: one frame per point, first view only.
      for (int size : hw_sizes) {
        for (int m : {kPlain, kLeap}) {
          for (int pipes : {4, 9, 16}) {
            RendererOptions ro;
            ro.params["pipelines"] = std::to_string(pipes);
            auto r = scene_renderer("systemc", ro, volume, field, tf);
            Effects e;
            e.leap = kModes[m];
            r->set_effects(e);
            const Frame fr = r->render(views.front().camera, size, size);
            HwPoint h;
            h.phantom = kind;
            h.size = size;
            h.method = kNames[m];
            h.pipelines = pipes;
            h.cycles = fr.stats.counters.count("cycles") ? fr.stats.counters.at("cycles") : 0.0;
            h.fps = fr.stats.counters.count("fps_modelled") ? fr.stats.counters.at("fps_modelled")
                                                            : 0.0;
            h.frame_ms = fr.stats.counters.count("frame_time_ms")
                             ? fr.stats.counters.at("frame_time_ms")
                             : 0.0;
            h.wall_s = fr.stats.ms / 1000.0;
            hw.push_back(h);
            std::printf(
                "%-6s %4d^2 systemc %-4s %2d pipelines: %.0f cycles, %.1f fps modelled "
                "(simulated in %.1f s)\n",
                kind.c_str(), size, h.method.c_str(), pipes, h.cycles, h.fps, h.wall_s);
            std::fflush(stdout);
          }
        }
      }
    }
  }
  const std::string load_after = load_average();

  std::ostringstream csv, md, hwcsv;
  csv << "phantom,size,threads,method,median_ms,median_ray_ms,median_raster_ms,mesh_ms,triangles,"
         "iterations_per_ray,samples_per_ray,leaps_per_ray,empty_vox,rays_per_s_core,"
         "samples_per_s_core\n";
  for (const Cell& c : cells) {
    char line[360];
    std::snprintf(
        line, sizeof line, "%s,%d,%d,%s,%.3f,%.3f,%.3f,%.1f,%.0f,%.2f,%.2f,%.3f,%.2f,%.4g,%.4g\n",
        c.phantom.c_str(), c.size, c.threads, c.method.c_str(), c.median_ms, c.median_ray_ms,
        c.median_raster_ms, c.mesh_ms, c.triangles, c.iterations_per_ray, c.samples_per_ray,
        c.leaps_per_ray, c.empty_vox, c.rays_per_s_core(), c.samples_per_s_core());
    csv << line;
  }
  md << "Load average (1, 5, 15 min) before: " << load_before << "; after: " << load_after << ". "
     << a.frames << " timed frames per view and method, methods alternating; medians.\n\n"
     << "Volumes: ";
  for (size_t i = 0; i < volumes.size(); ++i) md << (i ? ", " : "") << volumes[i];
  md << ".\n\nRay time in ms per frame (Z-buffer without its rasterisation, which is listed "
        "separately, as the paper's table leaves out its surface rendering).\n\n"
     << "Pure is plain ray casting, as in the paper (every sample interpolated and classified); "
        "Pure + cell test is the software backend's default pure, which first tests each "
        "sample's cell maximum and so already skips empty cells one sample at a time.\n\n"
     << "| data | image | threads | Pure | Pure + cell test | Z-buffer | New (leap) | raster | "
        "New/Z-buffer | Pure/New | (Pure + cell test)/New | empty vox | jumps/ray | samples/ray "
        "pure, zbuffer, leap | New: rays/s, samples/s per core |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i + kMethods - 1 < cells.size(); i += kMethods) {
    const Cell &p = cells[i + kPlain], &o = cells[i + kPureOcc], &z = cells[i + kZbuffer],
               &l = cells[i + kLeap];
    const double leap_ms = std::max(l.median_ray_ms, 1e-9);
    char line[520];
    std::snprintf(line, sizeof line,
                  "| %s | %d² | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2fx | %.2fx | %.2fx | "
                  "%.1f | %.2f | %.0f, %.0f, %.0f | %.3g, %.3g |\n",
                  p.phantom.c_str(), p.size, p.threads, p.median_ray_ms, o.median_ray_ms,
                  z.median_ray_ms, l.median_ray_ms, z.median_raster_ms,
                  l.median_ray_ms / std::max(z.median_ray_ms, 1e-9), p.median_ray_ms / leap_ms,
                  o.median_ray_ms / leap_ms, l.empty_vox, l.leaps_per_ray, p.samples_per_ray,
                  z.samples_per_ray, l.samples_per_ray, l.rays_per_s_core(),
                  l.samples_per_s_core());
    md << line;
  }
  if (threads.size() > 1) {
    // Cells run phantom, size, thread count, method; the thread counts alternated frame by frame.
    md << "\nSpeed-up over " << threads.front()
       << " thread(s), ray time (thread counts alternating frame by frame):\n\n"
       << "| data | image | threads | Pure | Pure + cell test | Z-buffer | New (leap) |\n"
       << "|---|---|---|---|---|---|---|\n";
    const size_t per_size = threads.size() * kMethods;
    for (size_t i = 0; i + per_size - 1 < cells.size(); i += per_size) {
      for (size_t ti = 1; ti < threads.size(); ++ti) {
        const Cell* base = &cells[i];
        const Cell* c = &cells[i + ti * kMethods];
        const auto up = [&](int m) {
          return base[m].median_ray_ms / std::max(c[m].median_ray_ms, 1e-9);
        };
        char line[240];
        std::snprintf(line, sizeof line, "| %s | %d² | %d | %.2fx | %.2fx | %.2fx | %.2fx |\n",
                      c->phantom.c_str(), c->size, c->threads, up(kPlain), up(kPureOcc),
                      up(kZbuffer), up(kLeap));
        md << line;
      }
    }
  }
  md << "\nSurface extraction (Marching Cubes at the TF's transparency threshold):\n\n"
     << "| data | threads | triangles | extraction ms |\n|---|---|---|---|\n";
  for (const Cell& c : cells) {
    if (c.method != std::string("zbuffer") || c.size != sizes.front()) continue;
    char line[160];
    std::snprintf(line, sizeof line, "| %s | %d | %.0f | %.1f |\n", c.phantom.c_str(), c.threads,
                  c.triangles, c.mesh_ms);
    md << line;
  }
  const int dilate = a.zbuffer_dilate.empty() ? 2 : std::atoi(a.zbuffer_dilate.c_str());
  const std::string margin =
      a.zbuffer_margin.empty() ? "one cell diagonal" : a.zbuffer_margin + " mm";
  md << "\nZ-buffer images against pure (all views): the start used above (" << margin
     << " before the nearest depth of " << 2 * dilate + 1 << "x" << 2 * dilate + 1
     << " pixels) and the paper's start at the depth itself:\n\n"
     << "| data | image | default start = pure | default: pixels differing, max channel "
        "difference | paper's start: pixels differing | max channel difference | worst PSNR dB "
        "|\n|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < accs.size(); ++i) {
    const ZAccuracy& z = accs[i];
    char line[240];
    std::snprintf(line, sizeof line, "| %s | %d² | %s | %zu, %d | %zu of %zu | %d | %.1f |\n",
                  acc_keys[i].first.c_str(), acc_keys[i].second,
                  z.identical ? "bit-identical" : "differs", z.diff_pixels, z.max_diff,
                  z.exact_diff_pixels, z.pixels, z.exact_max_diff, z.exact_psnr_db);
    md << line;
  }
  std::ostringstream lcsv;
  if (!layout_cells.empty()) {
    lcsv << "phantom,size,threads,layout,pure_median_ms,leap_median_ms,pure_ratio,leap_ratio,"
            "same_image\n";
    md << "\nMemory layout of the padded grids (volume records, cell grids and Ds), pure and leap "
          "frames alternating over the layouts; ratio to the first layout:\n\n"
       << "| data | image | threads | layout | Pure ms | ratio | New (leap) ms | ratio | same "
          "image "
          "|\n|---|---|---|---|---|---|---|---|---|\n";
    const size_t n = a.layouts.size();
    for (size_t i = 0; i < layout_cells.size(); ++i) {
      const LayoutCell& c = layout_cells[i];
      const LayoutCell& first = layout_cells[i - i % n];
      const double pr = c.pure_ms / std::max(first.pure_ms, 1e-9);
      const double lr = c.leap_ms / std::max(first.leap_ms, 1e-9);
      char line[240];
      std::snprintf(line, sizeof line, "| %s | %d² | %d | %s | %.2f | %.3f | %.2f | %.3f | %s |\n",
                    c.phantom.c_str(), c.size, c.threads, c.layout.c_str(), c.pure_ms, pr,
                    c.leap_ms, lr, c.same_image ? "yes" : "no");
      md << line;
      std::snprintf(line, sizeof line, "%s,%d,%d,%s,%.3f,%.3f,%.4f,%.4f,%d\n", c.phantom.c_str(),
                    c.size, c.threads, c.layout.c_str(), c.pure_ms, c.leap_ms, pr, lr,
                    int(c.same_image));
      lcsv << line;
    }
  }
  if (!hw.empty()) {
    hwcsv << "phantom,size,method,pipelines,cycles,fps_modelled,frame_ms_modelled,sim_wall_s\n";
    md << "\nAccelerator model (systemc backend), modelled fps by pipelines, standing in for the "
          "paper's processors (first view):\n\n"
       << "| data | image | method | 4 | 9 | 16 |\n|---|---|---|---|---|---|\n";
    for (size_t i = 0; i + 2 < hw.size(); i += 3) {
      char line[200];
      std::snprintf(line, sizeof line, "| %s | %d² | %s | %.1f | %.1f | %.1f |\n",
                    hw[i].phantom.c_str(), hw[i].size, hw[i].method.c_str(), hw[i].fps,
                    hw[i + 1].fps, hw[i + 2].fps);
      md << line;
    }
    for (const HwPoint& h : hw) {
      char line[200];
      std::snprintf(line, sizeof line, "%s,%d,%s,%d,%.0f,%.3f,%.4f,%.2f\n", h.phantom.c_str(),
                    h.size, h.method.c_str(), h.pipelines, h.cycles, h.fps, h.frame_ms, h.wall_s);
      hwcsv << line;
    }
  }
  if (!a.out_dir.empty()) {
    imageio::write_text_file((fs::path(a.out_dir) / "bench.csv").string(), csv.str());
    imageio::write_text_file((fs::path(a.out_dir) / "bench.md").string(), md.str());
    if (!hw.empty()) {
      imageio::write_text_file((fs::path(a.out_dir) / "bench_hw.csv").string(), hwcsv.str());
    }
    if (!layout_cells.empty()) {
      imageio::write_text_file((fs::path(a.out_dir) / "bench_layout.csv").string(), lcsv.str());
    }
    imageio::write_image(plot_times(cells, a.phantoms),
                         (fs::path(a.out_dir) / "bench.png").string());
  }
  outputs.keep();
  std::printf("\n%s", md.str().c_str());
  return 0;
}

}  // namespace leapcast::app
