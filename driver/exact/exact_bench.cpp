// Timings of the exact backend on the pipe phantom: pure vs leap, 256^2 and 512^2, 1 and 2
// threads. Not a test: it prints figures for docs/architecture.md.
#include <algorithm>
#include <cstdio>
#include <ctime>

#include "leapcast/renderer.hpp"
#include "test_scene.hpp"

int main() {
  using namespace leapcast;
  // The paper's pipe: 20 mm radius, 0.5 x 0.5 x 1 mm voxels (here 128 x 128 x 107).
  const exact::PipeScene scene = exact::make_pipe_scene(128, 107, 0.5, 1.0, 20.0);
  Camera cam;
  cam.position = scene.axis_start + glm::dvec3(2.0, 1.0, 5.0);
  cam.look_at = scene.axis_end;
  cam.up = {0, 1, 0};
  cam.fov_y_deg = 90;
  std::printf("%-6s %-5s %-7s %9s %10s %10s %8s\n", "size", "method", "threads", "ms", "iter/ray",
              "samples", "leaps");
  for (int size : {256, 512}) {
    for (LeapMode mode : {LeapMode::kPure, LeapMode::kLossless}) {
      for (int threads : {1, 2}) {
        RendererOptions opt;
        opt.threads = threads;
        auto r = make_renderer("exact", opt);
        r->set_volume(scene.volume);
        r->set_distance_field(scene.field);
        r->set_transfer_function(transfer_function_preset("wall"));
        Effects fx;
        fx.leap = mode;
        r->set_effects(fx);
        r->render(cam, size, size);  // warm-up: compiles the memories
        double best = 1e30, best_cpu = 1e30;
        Frame f;
        for (int rep = 0; rep < 3; ++rep) {
          const std::clock_t c0 = std::clock();
          f = r->render(cam, size, size);
          best_cpu = std::min(best_cpu, 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC);
          best = std::min(best, f.stats.ms);
        }
        std::printf("%-6d %-5s %-7d %9.1f %9.1f %10.2f %10llu %8llu\n", size,
                    f.stats.method.c_str(), threads, best, best_cpu,
                    f.stats.mean_iterations_per_ray(),
                    static_cast<unsigned long long>(f.stats.samples),
                    static_cast<unsigned long long>(f.stats.leaps));
      }
    }
  }
  return 0;
}
