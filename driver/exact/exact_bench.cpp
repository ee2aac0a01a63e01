// Times exact against software on the pipe phantom: pure and lossless leap, 256^2 and 512^2.
// `exact` runs with both memory views (banked: the 8 device banks as the hardware addresses
// them; linear: the padded linear copy, the default). The three renderers alternate frame by
// frame in one run and the medians are compared, so machine load moves them alike.
// Not a test: it prints figures for docs/architecture.md.
// Usage: leapcast_exact_bench [repeats=5] [threads=1]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

#include "leapcast/renderer.hpp"
#include "test_scene.hpp"

namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace leapcast;
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  // The paper's pipe: 20 mm radius, 0.5 x 0.5 x 1 mm voxels (here 128 x 128 x 107).
  const exact::PipeScene scene = exact::make_pipe_scene(128, 107, 0.5, 1.0, 20.0);
  Camera cam;
  cam.position = scene.axis_start + glm::dvec3(2.0, 1.0, 5.0);
  cam.look_at = scene.axis_end;
  cam.up = {0, 1, 0};
  cam.fov_y_deg = 90;
  struct Method {
    const char* label;
    const char* backend;
    const char* memory;
  };
  const std::vector<Method> methods = {
      {"software", "software", nullptr},
      {"exact-banked", "exact", "banked"},
      {"exact-linear", "exact", "linear"},
  };
  std::printf("%d repeats, %d thread(s), medians; ratio = method / software\n", repeats, threads);
  std::printf("%-6s %-8s %-13s %9s %9s %7s %7s %10s %8s\n", "size", "leap", "method", "wall ms",
              "CPU ms", "wall x", "CPU x", "samples", "leaps");
  for (int size : {256, 512}) {
    for (LeapMode mode : {LeapMode::kPure, LeapMode::kLossless}) {
      std::vector<std::unique_ptr<Renderer>> rs;
      for (const Method& m : methods) {
        RendererOptions opt;
        opt.threads = threads;
        if (m.memory) opt.params["memory"] = m.memory;
        auto r = make_renderer(m.backend, opt);
        r->set_volume(scene.volume);
        r->set_distance_field(scene.field);
        r->set_transfer_function(transfer_function_preset("wall"));
        Effects fx;
        fx.leap = mode;
        r->set_effects(fx);
        r->render(cam, size, size);  // warm-up: compiles the memories
        rs.push_back(std::move(r));
      }
      std::vector<std::vector<double>> wall(methods.size()), cpu(methods.size());
      std::vector<Frame> last(methods.size());
      for (int rep = 0; rep < repeats; ++rep) {
        for (size_t k = 0; k < methods.size(); ++k) {
          const double c0 = cpu_ms();
          last[k] = rs[k]->render(cam, size, size);
          cpu[k].push_back(cpu_ms() - c0);
          wall[k].push_back(last[k].stats.ms);
        }
      }
      const double sw_wall = median(wall[0]), sw_cpu = median(cpu[0]);
      for (size_t k = 0; k < methods.size(); ++k) {
        std::printf("%-6d %-8s %-13s %9.1f %9.1f %7.2f %7.2f %10llu %8llu\n", size,
                    to_string(mode).c_str(), methods[k].label, median(wall[k]), median(cpu[k]),
                    median(wall[k]) / sw_wall, median(cpu[k]) / sw_cpu,
                    static_cast<unsigned long long>(last[k].stats.samples),
                    static_cast<unsigned long long>(last[k].stats.leaps));
      }
      // The two memory views must agree bit for bit (the tests check it too).
      if (last[1].image.rgba != last[2].image.rgba ||
          last[1].stats.samples != last[2].stats.samples) {
        std::fprintf(stderr, "exact banked and linear images differ\n");
        return 1;
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
