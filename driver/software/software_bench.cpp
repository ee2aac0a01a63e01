// Times the software backend inside a paper-style pipe: pure vs lossless leap vs the paper's leap,
// at 256^2 and 512^2 with 1 and 2 threads. Not a test: it prints numbers and asserts nothing.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <time.h>

#include "software_renderer.hpp"
#include "test_volumes.hpp"

using namespace leapcast;

namespace {
// CPU time of the whole process: on a machine shared with other jobs this moves far less than
// wall-clock time, so it is the better figure for single-thread comparisons.
double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  // Optional: only this method ("pure", "leap", "paper") at 512^2, 1 thread (for profiling).
  const std::string only = argc > 2 ? argv[2] : "";
  const Shading shading = argc > 3 ? parse_shading(argv[3]) : Shading::kPhong;
  // Optional: "clear" renders with a fully transparent TF (rays only leap or sample empty space),
  // "away" points the camera out of the volume (per-ray setup cost only).
  const std::string scenario = argc > 4 ? argv[4] : "";
  const std::string lanes = argc > 5 ? argv[5] : "1";
  // Optional: "big" makes a patient-sized volume (512x512x400 voxels, 0.5 x 0.5 x 1 mm), so
  // that the grids are far larger than the caches, as in the colon phantom.
  const bool big = argc > 6 && std::string(argv[6]) == "big";
  const std::string tile = argc > 7 ? argv[7] : "16x16";
  software::testing::TubeSpec spec;
  // The paper's pipe: 20 mm radius, 0.5 x 0.5 x 1 mm voxels.
  spec.dims = big ? glm::ivec3(512, 512, 400) : glm::ivec3(192, 192, 200);
  spec.spacing_mm = {0.5, 0.5, 1.0};
  spec.radius_mm = 20.0;
  const auto scene = software::testing::make_tube(spec);
  std::printf(
      "pipe %dx%dx%d, spacing %.1fx%.1fx%.1f mm, radius %.0f mm, step 0.25 mm, "
      "TF wall, phong, central gradient, ERT 0.95\n",
      spec.dims.x, spec.dims.y, spec.dims.z, spec.spacing_mm.x, spec.spacing_mm.y,
      spec.spacing_mm.z, spec.radius_mm);
  Camera cam;
  cam.position = {scene.axis_mm.x + 3.0, scene.axis_mm.y - 2.0, 20.0};
  cam.look_at = cam.position + glm::dvec3(0.15, 0.1, 1.0);
  cam.up = {0, 1, 0};
  cam.fov_y_deg = 90;
  if (scenario == "away") cam.look_at = cam.position - glm::dvec3(0.15, 0.1, 1.0);
  const TransferFunction clear({{-1024, 0, 0, 0, 0}, {3071, 0, 0, 0, 0}}, "clear");

  std::printf("%-6s %5s %3s %9s %9s %8s %8s %8s %8s %8s\n", "method", "size", "thr", "ms(best)",
              "cpu-ms", "iter/ray", "leap/ray", "smp/ray", "shd/ray", "emptyvox");
  for (const std::string partition : {"tiles", "interleaved"}) {
    std::printf("partition %s\n", partition.c_str());
    for (int size : {256, 512}) {
      for (int threads : {1, 2}) {
        for (LeapMode mode : {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper}) {
          if (partition != "tiles" && mode != LeapMode::kLossless) continue;
          if (!only.empty() &&
              (only != to_string(mode) || size != 512 || threads != 1 || partition != "tiles")) {
            continue;
          }
          software::SoftwareRenderer r(
              {threads, {{"partition", partition}, {"lanes", lanes}, {"tile", tile}}});
          r.set_volume(scene.volume);
          r.set_distance_field(scene.field);
          if (scenario == "clear") r.set_transfer_function(clear);
          Effects fx;
          fx.leap = mode;
          fx.shading = shading;
          r.set_effects(fx);
          Frame f = r.render(cam, size, size);  // warm-up: builds the LUT and the padded field
          if (f.stats.counters["cell_distance_ms"] > 0) {
            std::printf("(cell distance built in %.1f ms)\n", f.stats.counters["cell_distance_ms"]);
          }
          double best = 1e30;
          const double cpu0 = cpu_ms();
          for (int k = 0; k < repeats; ++k) {
            f = r.render(cam, size, size);
            best = std::min(best, f.stats.ms);
          }
          const double cpu = (cpu_ms() - cpu0) / repeats;
          const double rays = double(f.stats.rays);
          std::printf("%-6s %5d %3d %9.2f %9.2f %8.2f %8.2f %8.2f %8.2f %8.2f\n",
                      f.stats.method.c_str(), size, threads, best, cpu,
                      f.stats.mean_iterations_per_ray(), f.stats.mean_leaps_per_ray(),
                      double(f.stats.samples) / rays, double(f.stats.shaded) / rays,
                      f.stats.mean_empty_vox());
        }
      }
    }
  }
  if (!only.empty()) return 0;
  // Biopsy reuse at a fixed camera starts each ray at its first possibly visible sample: close to
  // the oracle that knows where the wall begins. The same TF is sent again, so the frame differs
  // from a fresh one only in where rays start.
  software::SoftwareRenderer r({2, {}});
  r.set_volume(scene.volume);
  r.set_distance_field(scene.field);
  Effects fx;
  fx.biopsy_reuse = true;
  r.set_effects(fx);
  r.render(cam, 512, 512);
  r.set_transfer_function(transfer_function_preset("wall"));
  double best = 1e30;
  Frame f;
  for (int k = 0; k < repeats; ++k) {
    f = r.render(cam, 512, 512);
    best = std::min(best, f.stats.ms);
  }
  std::printf(
      "biopsy reuse (TF edit at a fixed camera) 512 2 threads: %.2f ms, %.2f iter/ray, "
      "reused %.0f\n",
      best, f.stats.mean_iterations_per_ray(), f.stats.counters["biopsy_reused"]);
  return 0;
}
