// leapcast bench --volumepro: the accelerator model under VolumePro 500's conditions (Pfister,
// Hardenbergh, Knittel, Lauer and Seiler, "The VolumePro Real-Time Ray-Casting System", SIGGRAPH
// 1999, pp. 251-260): a 256^3 volume cast orthographically along its slices, one sample per
// voxel step, every sample classified, Phong-shaded and composited, no empty-space skipping and
// no early termination. A benchmark: it prints figures and asserts nothing about time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/renderer.hpp"
#include "stats_json.hpp"

namespace leapcast::app {

namespace {

// VolumePro 500's published figures (the paper's abstract): more than 500 M interpolated,
// Phong-illuminated, composited samples per second, enough for 256^3 at 30 frames per second.
// The 4 pipelines at 125 MHz are the figures (one sample per pipeline per clock).
constexpr double kVpSamplesPerS = 500e6;
constexpr double kVpFps = 30.0;
constexpr int kVpPipelines = 4;
constexpr double kVpClockMhz = 125.0;

// Opacity above zero at every CT value, so that every sample is classified, shaded and
// composited as VolumePro does; low enough per mm that no ray saturates before the far face.
TransferFunction everywhere_visible_tf() {
  return TransferFunction({{-1024.0, 0.30, 0.30, 0.35, 0.0005},
                           {-200.0, 0.80, 0.55, 0.45, 0.002},
                           {100.0, 0.95, 0.85, 0.75, 0.01},
                           {3071.0, 1.00, 1.00, 1.00, 0.02}},
                          "volumepro");
}

// The backend --volumepro runs on: systemc or rtl, and built.
std::string volumepro_backend(const BenchArgs& a) {
  if (a.vp_volume < 16 || a.vp_volume > 1024) {
    throw InputError("--volume-size: must be in [16, 1024], got " + std::to_string(a.vp_volume));
  }
  if (a.vp_size < 1 || a.vp_size > a.vp_volume) {
    throw InputError("--size: must be in [1, --volume-size = " + std::to_string(a.vp_volume) +
                     "], got " + std::to_string(a.vp_size));
  }
  const std::string backend = a.backend.empty() ? "systemc" : a.backend;
  if (backend != "systemc" && backend != "rtl") {
    throw InputError("--backend: --volumepro models the accelerator: systemc or rtl, got '" +
                     backend + "'");
  }
  const std::vector<std::string> names = renderer_names();
  if (std::find(names.begin(), names.end(), backend) == names.end()) {
    throw InputError("--backend: this build has no " + backend +
                     " backend (configure with LEAPCAST_WITH_HW)");
  }
  return backend;
}

RendererOptions volumepro_options(const BenchArgs& a) {
  RendererOptions ro = renderer_options(0, a.params);
  ro.params.try_emplace("pipelines", std::to_string(kVpPipelines));
  ro.params.try_emplace("clock_mhz", "125");
  // The memory design that reaches the one-operation-per-stage ceiling here (docs/architecture.md,
  // "Measured: VolumePro 500's conditions"): the brick cache, 16x8 ray tiles, one tile's 128 rays
  // in flight, bricks in Morton order in DRAM. Each --param overrides its default.
  ro.params.try_emplace("memory", "cache");
  ro.params.try_emplace("ray_tile", "16");
  ro.params.try_emplace("ray_tile_rows", "8");
  ro.params.try_emplace("rays_in_flight", "128");
  ro.params.try_emplace("dram_brick_order", "1");
  // The loop test where the index advances: no position trip spent on ending a ray, so the
  // position stage is no longer the one stage that issues more than once per sample.
  ro.params.try_emplace("ray_end_early", "1");
  // Misses park in miss slots, so a miss costs the voxel stage one turn, not two.
  ro.params.try_emplace("cache_miss_slots", "32");
  return ro;
}

// An orthographic camera looking along +z through the middle of the volume, its image as high as
// the volume.
Camera along_slices(const Volume& volume) {
  const glm::dvec3 ext = glm::dvec3(volume.dims) * volume.spacing_mm;
  const glm::dvec3 lo = volume.origin_mm - 0.5 * volume.spacing_mm;
  Camera cam;
  cam.projection = Projection::kOrthographic;
  cam.position = {lo.x + 0.5 * ext.x, lo.y + 0.5 * ext.y, lo.z - 2.0};
  cam.look_at = cam.position + glm::dvec3(0.0, 0.0, 1.0);
  cam.up = {0.0, 1.0, 0.0};
  cam.ortho_height_mm = ext.y;
  return cam;
}

// The frame's figures, as VolumePro's are stated.
struct VpFigures {
  double wall_s = 0.0;
  double cycles = 0.0, clock_mhz = 0.0, pipelines = 0.0, samples = 0.0, shaded = 0.0;
  double rate = 0.0;       // samples per modelled second
  double per_clock = 0.0;  // samples per pipeline per clock
  double bytes_per_sample = 0.0, energy_uj = 0.0;
  double fps_full = 0.0;  // frames per second of a full view, one ray per voxel column
};

VpFigures figures_of(const FrameStats& st, int vp_volume, double wall_s) {
  VpFigures v;
  v.wall_s = wall_s;
  v.cycles = counter(st, "cycles");
  v.clock_mhz = counter(st, "clock_mhz");
  v.pipelines = counter(st, "pipelines");
  v.samples = double(st.samples);
  v.shaded = double(st.shaded);
  const double seconds = v.cycles / (v.clock_mhz * 1e6);
  v.rate = seconds > 0 ? v.samples / seconds : 0.0;
  v.per_clock = v.cycles > 0 ? v.samples / (v.cycles * v.pipelines) : 0.0;
  // Traffic and energy as the driver prices every frame (model/cost).
  v.bytes_per_sample = counter(st, "bytes_per_sample");
  v.energy_uj = counter(st, "energy.total_uj");
  const double full_samples = std::pow(double(vp_volume), 3.0);  // a 256^2 view of 256^3
  v.fps_full = v.rate / full_samples;
  return v;
}

double energy_per_sample_pj(const VpFigures& v) {
  return v.samples > 0 ? v.energy_uj * 1e6 / v.samples : 0.0;
}

// The memory=cache rows: bytes from the backing store, and where the frame's time goes: the share
// of cycles the DRAM data bus moved data (its bandwidth limit is 1.0), the share of brick reads
// that changed a row, and the share of cache accesses that waited for a fill.
void backing_store_rows(std::ostringstream& md, const FrameStats& st, const VpFigures& v) {
  char line[512];
  const double dram = counter(st, "mem.dram_bytes");
  if (dram <= 0) return;
  std::snprintf(line, sizeof line,
                "| bytes/sample from the backing store (memory=cache) | %.2f | | |\n",
                v.samples > 0 ? dram / v.samples : 0.0);
  md << line;
  const double reads = counter(st, "mem.dram_row_hits") + counter(st, "mem.dram_row_misses");
  const double accesses =
      counter(st, "mem.cache_access_hits") + counter(st, "mem.cache_access_misses");
  std::snprintf(line, sizeof line,
                "| DRAM data bus busy / row misses per read / cache accesses that waited | "
                "%.3f / %.3f / %.4f | | |\n",
                v.cycles > 0 ? counter(st, "mem.dram_bus_cycles") / v.cycles : 0.0,
                reads > 0 ? counter(st, "mem.dram_row_misses") / reads : 0.0,
                accesses > 0 ? counter(st, "mem.cache_access_misses") / accesses : 0.0);
  md << line;
}

std::string volumepro_markdown(const BenchArgs& a, const std::string& backend, const Volume& volume,
                               const Effects& fx, const Frame& f, const VpFigures& v) {
  std::ostringstream md;
  char line[512];
  md << "# leapcast under VolumePro 500's conditions\n\n";
  std::snprintf(line, sizeof line,
                "Run: %s backend, pipe phantom %dx%dx%d (%.1fx%.1fx%.1f mm voxels), orthographic "
                "along z, %dx%d image, step %.2f mm (one sample per slice), Phong on every "
                "sample (TF opacity > 0 at every value), central gradient, pure sampling (no "
                "leaping), no early termination, %g pipelines at %g MHz; simulated in %.1f s.\n\n",
                backend.c_str(), volume.dims.x, volume.dims.y, volume.dims.z, volume.spacing_mm.x,
                volume.spacing_mm.y, volume.spacing_mm.z, a.vp_size, a.vp_size, fx.step_mm,
                v.pipelines, v.clock_mhz, v.wall_s);
  md << line;
  md << "| figure | leapcast (modelled) | VolumePro 500 (published) | ratio |\n"
        "|---|---|---|---|\n";
  std::snprintf(line, sizeof line, "| samples/s | %.1f M | %.0f M | %.3f |\n", v.rate / 1e6,
                kVpSamplesPerS / 1e6, v.rate / kVpSamplesPerS);
  md << line;
  std::snprintf(line, sizeof line, "| samples per pipeline per clock | %.3f | 1 | %.3f |\n",
                v.per_clock, v.per_clock);
  md << line;
  // VolumePro's frame rate is for 256^3; another volume size gets no ratio.
  char ratio[32] = "";
  if (a.vp_volume == 256) std::snprintf(ratio, sizeof ratio, "%.3f", v.fps_full / kVpFps);
  std::snprintf(
      line, sizeof line,
      "| %d^3 frames/s (%d^2 view, one ray per voxel column) | %.1f | %.0f (256^3) | %s |\n",
      a.vp_volume, a.vp_volume, v.fps_full, kVpFps, ratio);
  md << line;
  std::snprintf(line, sizeof line,
                "| bytes/sample (on-chip memory words read and written) | %.1f | | |\n",
                v.bytes_per_sample);
  md << line;
  std::snprintf(line, sizeof line,
                "| energy per sample (dynamic, 45 nm, docs/cost.md) | %.1f pJ | | |\n",
                energy_per_sample_pj(v));
  md << line;
  backing_store_rows(md, f.stats, v);
  std::snprintf(line, sizeof line,
                "\nThis frame: %.0f cycles, %.0f samples (%.0f shaded), %.0f rays.\n", v.cycles,
                v.samples, v.shaded, double(f.stats.rays));
  md << line;
  md << "\nVolumePro 500: H. Pfister, J. Hardenbergh, J. Knittel, H. Lauer, L. Seiler, \"The "
        "VolumePro Real-Time Ray-Casting System\", SIGGRAPH 1999, pp. 251-260, "
        "doi:10.1145/311535.311563 (abstract: more than 500 million interpolated, Phong "
        "illuminated, composited samples per second, a 256^3 volume at 30 frames per second); "
        "4 pipelines at 125 MHz as stated in leapcast issue 15.\n";
  return md.str();
}

nlohmann::json volumepro_json(const BenchArgs& a, const std::string& backend, const Volume& volume,
                              const Effects& fx, const Frame& f, const VpFigures& v) {
  return {{"backend", backend},
          {"volume", {volume.dims.x, volume.dims.y, volume.dims.z}},
          {"image", {a.vp_size, a.vp_size}},
          {"step_mm", fx.step_mm},
          {"pipelines", v.pipelines},
          {"clock_mhz", v.clock_mhz},
          {"cycles", v.cycles},
          {"samples", v.samples},
          {"shaded", v.shaded},
          {"samples_per_s", v.rate},
          {"samples_per_pipeline_clock", v.per_clock},
          {"bytes_per_sample", v.bytes_per_sample},
          {"energy_per_sample_pj", energy_per_sample_pj(v)},
          {"full_frame_fps", v.fps_full},
          {"sim_wall_s", v.wall_s},
          {"counters", f.stats.counters}};
}

}  // namespace

int run_bench_volumepro(const BenchArgs& a) {
  const std::string backend = volumepro_backend(a);
  auto renderer = make_renderer(backend, volumepro_options(a));  // bad --param values fail here
  if (!a.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out_dir, ec);
    if (ec) throw InputError(a.out_dir + ": cannot create folder: " + ec.message());
  }

  // The pipe phantom on an N^3 grid (0.5 x 0.5 x 1 mm): rays run along z, one per voxel column
  // at a full-size image, and a step of one z spacing puts one sample on every slice.
  prep::PhantomOptions po;
  po.kind = "pipe";
  po.dims = {a.vp_volume, a.vp_volume, a.vp_volume};
  po.threads = 2;
  if (!a.quiet) std::fprintf(stderr, "volumepro: generating the %d^3 pipe phantom\n", a.vp_volume);
  prep::Phantom ph = prep::make_phantom(po);
  auto volume = std::make_shared<Volume>(std::move(ph.volume));
  const Camera cam = along_slices(*volume);
  Effects fx;
  fx.shading = Shading::kPhong;
  fx.gradient = Gradient::kCentral;
  fx.leap = LeapMode::kPure;
  fx.early_termination = 1.0;
  fx.step_mm = volume->spacing_mm.z;
  renderer->set_volume(volume);
  renderer->set_transfer_function(everywhere_visible_tf());
  renderer->set_lighting(Lighting{});
  renderer->set_effects(fx);

  if (!a.quiet) {
    std::fprintf(stderr, "volumepro: rendering %dx%d on %s (the SystemC model is slow)\n",
                 a.vp_size, a.vp_size, backend.c_str());
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Frame f = renderer->render(cam, a.vp_size, a.vp_size);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const VpFigures v = figures_of(f.stats, a.vp_volume, wall_s);

  const std::string md = volumepro_markdown(a, backend, *volume, fx, f, v);
  std::fputs(md.c_str(), stdout);
  if (!a.out_dir.empty()) {
    const std::string base = (std::filesystem::path(a.out_dir) / "volumepro").string();
    io::write_file(base + ".md", md);
    io::write_file(base + ".json", volumepro_json(a, backend, *volume, fx, f, v).dump(2) + "\n");
  }
  return 0;
}

}  // namespace leapcast::app
