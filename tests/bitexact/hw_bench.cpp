// Frame timing of the hardware backends inside the colon phantom: simulated cycles per second,
// wall seconds per frame and the modelled frame rate for a sweep of pipelines and image sizes.
// Usage: leapcast_hw_bench [dim_xy] [backend] [sizes...]; prints one line per configuration.
// LEAPCAST_BENCH_QUICK=1 runs only one configuration per size: the defaults, overridden by
// LEAPCAST_BENCH_PARAMS="name=value,name=value", and prints each stage's busy fraction.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"

using namespace leapcast;

int main(int argc, char** argv) {
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 1);
  const int dim = argc > 1 ? std::atoi(argv[1]) : 512;
  const std::string backend = argc > 2 ? argv[2] : "systemc";
  std::vector<int> sizes;
  for (int i = 3; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {256, 512};

  const auto t0 = std::chrono::steady_clock::now();
  prep::PhantomOptions o;
  o.kind = "colon";
  const glm::ivec3 full = prep::default_phantom_dims("colon");
  o.dims = {dim, dim, int(double(full.z) * dim / full.x)};
  prep::Phantom p = prep::make_phantom(o);
  const prep::PrepResult pr = prep::prepare(p.volume);
  auto volume = std::make_shared<Volume>(std::move(p.volume));
  auto field = std::make_shared<DistanceField>(pr.field);
  std::printf("colon %dx%dx%d prepared in %.1f s\n", volume->dims.x, volume->dims.y, volume->dims.z,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  Effects fx;  // Phong, central gradient, lossless leap, step 0.25 mm, termination 0.95
  auto run = [&](const std::string& name, RendererOptions opt, int size, const char* label) {
    auto r = make_renderer(name, opt);
    r->set_volume(volume);
    r->set_distance_field(field);
    r->set_effects(fx);
    const Frame f = r->render(pr.camera, size, size);
    const auto& c = f.stats.counters;
    std::printf(
        "%-8s %-18s %4d^2 cycles %10.0f  fps@200MHz %7.1f  wall %6.2f s  sim %6.2f Mcyc/s  "
        "samples %llu leaps %llu\n",
        name.c_str(), label, size, c.at("cycles"), c.at("fps_modelled"), c.at("sim.wall_s"),
        c.at("sim.cycles_per_s") / 1e6, static_cast<unsigned long long>(f.stats.samples),
        static_cast<unsigned long long>(f.stats.leaps));
    std::fflush(stdout);
    return f;
  };
  const bool quick = std::getenv("LEAPCAST_BENCH_QUICK") != nullptr;
  for (int size : sizes) {
    if (quick) {
      RendererOptions opt;
      std::string params =
          std::getenv("LEAPCAST_BENCH_PARAMS") ? std::getenv("LEAPCAST_BENCH_PARAMS") : "";
      while (!params.empty()) {
        const size_t comma = params.find(',');
        const std::string kv = params.substr(0, comma);
        const size_t eq = kv.find('=');
        if (eq != std::string::npos) opt.params[kv.substr(0, eq)] = kv.substr(eq + 1);
        params = comma == std::string::npos ? "" : params.substr(comma + 1);
      }
      const Frame f = run(backend, opt, size, "custom");
      const double cycles = f.stats.counters.at("cycles");
      const double pipes = f.stats.counters.at("pipelines");
      for (const auto& [name, v] : f.stats.counters) {
        if (name.size() > 5 && name.substr(name.size() - 5) == ".busy" && v > 0) {
          std::printf("  %-22s busy %5.1f%%\n", name.c_str(), 100.0 * v / (cycles * pipes));
        }
      }
      continue;
    }
    for (int pipes : {1, 2, 4, 8}) {
      RendererOptions opt;
      opt.params["pipelines"] = std::to_string(pipes);
      const std::string label = "pipes=" + std::to_string(pipes);
      run(backend, opt, size, label.c_str());
    }
    RendererOptions ports;
    ports.params = {{"pipelines", "4"}, {"mem_ports", "4"}};
    run(backend, ports, size, "pipes=4 ports=4");
    RendererOptions noskip;
    noskip.params = {{"pipelines", "4"}, {"skip_unit", "off"}};
    run(backend, noskip, size, "pipes=4 skip=off");
  }
  return 0;
}
