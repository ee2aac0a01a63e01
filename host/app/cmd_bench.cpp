// leapcast bench: the paper's rendering-time table as measured on this machine. A benchmark, not a
// test: it prints figures and asserts nothing about time.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "progress.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

struct Cell {
  std::string phantom;
  int size = 0;
  int threads = 0;
  std::string method;
  double median_ms = 0.0;
  double iterations_per_ray = 0.0, samples_per_ray = 0.0, leaps_per_ray = 0.0, empty_vox = 0.0;
};

}  // namespace

int run_bench(const BenchArgs& a) {
  if (a.frames < 1 || a.frames > 1000) throw InputError("--frames: must be in [1, 1000]");
  std::vector<int> sizes, threads;
  for (const std::string& s : a.sizes) sizes.push_back(parse_dims(s + "x" + s, 2, "--sizes")[0]);
  threads = a.threads;
  for (int t : threads) {
    if (t < 1 || t > 256) throw InputError("--threads: each value must be in [1, 256]");
  }
  Progress progress(a.quiet);
  std::vector<Cell> cells;
  for (const std::string& kind : a.phantoms) {
    const PreparedPhantom pp = prepare_phantom(kind, a.small, 0, progress);
    const std::shared_ptr<const Volume>& volume = pp.volume;
    const std::shared_ptr<const DistanceField>& field = pp.field;
    const std::vector<NamedView> views = phantom_views(kind, pp.phantom);

    for (int size : sizes) {
      for (int t : threads) {
        RendererOptions ro;
        ro.threads = t;
        auto r = make_renderer(a.backend, ro);
        r->set_volume(volume);
        r->set_distance_field(field);
        r->set_transfer_function(transfer_function_preset("wall"));
        r->set_lighting(Lighting{});
        const LeapMode modes[2] = {LeapMode::kPure, LeapMode::kLossless};
        std::vector<double> ms[2];
        FrameStats total[2];
        // Pure and leap frames alternate so that machine noise hits both alike.
        for (int f = 0; f < a.frames; ++f) {
          for (const NamedView& v : views) {
            for (int m = 0; m < 2; ++m) {
              Effects e;
              e.leap = modes[m];
              r->set_effects(e);
              const Frame fr = r->render(v.camera, size, size);
              ms[m].push_back(fr.stats.ms);
              if (f == 0) {
                total[m].rays += fr.stats.rays;
                total[m].iterations += fr.stats.iterations;
                total[m].samples += fr.stats.samples;
                total[m].leaps += fr.stats.leaps;
                total[m].rays_hit += fr.stats.rays_hit;
                total[m].empty_vox_sum += fr.stats.empty_vox_sum;
              }
            }
          }
        }
        for (int m = 0; m < 2; ++m) {
          Cell c;
          c.phantom = kind;
          c.size = size;
          c.threads = t;
          c.method = m == 0 ? "pure" : "leap";
          // One view's frames are comparable with each other; the median over all views' frames
          // is the figure per frame.
          c.median_ms = median(ms[m]);
          c.iterations_per_ray = total[m].mean_iterations_per_ray();
          c.samples_per_ray = total[m].rays ? double(total[m].samples) / double(total[m].rays) : 0;
          c.leaps_per_ray = total[m].mean_leaps_per_ray();
          c.empty_vox = total[m].mean_empty_vox();
          cells.push_back(c);
        }
        const Cell& p = cells[cells.size() - 2];
        const Cell& l = cells.back();
        std::printf(
            "%-6s %4d^2 %d thr  pure %8.2f ms  leap %8.2f ms  pure/leap %5.2fx  "
            "iter/ray %6.1f -> %5.1f  leaps/ray %.2f  empty %.1f vox\n",
            kind.c_str(), size, t, p.median_ms, l.median_ms,
            p.median_ms / std::max(l.median_ms, 1e-9), p.iterations_per_ray, l.iterations_per_ray,
            l.leaps_per_ray, l.empty_vox);
        std::fflush(stdout);
      }
    }
  }

  std::ostringstream csv, md;
  csv << "phantom,size,threads,method,median_ms,iterations_per_ray,samples_per_ray,leaps_per_ray,"
         "empty_vox\n";
  md << "| data | image | threads | Pure ms | New (leap) ms | Pure/New | iterations/ray pure -> "
        "leap | jumps/ray | empty vox |\n|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i + 1 < cells.size(); i += 2) {
    const Cell &p = cells[i], &l = cells[i + 1];
    for (const Cell* c : {&p, &l}) {
      char line[256];
      std::snprintf(line, sizeof line, "%s,%d,%d,%s,%.3f,%.2f,%.2f,%.3f,%.2f\n", c->phantom.c_str(),
                    c->size, c->threads, c->method.c_str(), c->median_ms, c->iterations_per_ray,
                    c->samples_per_ray, c->leaps_per_ray, c->empty_vox);
      csv << line;
    }
    char line[256];
    std::snprintf(line, sizeof line,
                  "| %s | %d² | %d | %.2f | %.2f | %.2fx | %.1f -> %.1f | %.2f | %.1f |\n",
                  p.phantom.c_str(), p.size, p.threads, p.median_ms, l.median_ms,
                  p.median_ms / std::max(l.median_ms, 1e-9), p.iterations_per_ray,
                  l.iterations_per_ray, l.leaps_per_ray, l.empty_vox);
    md << line;
  }
  if (!a.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    if (ec) throw InputError(a.out_dir + ": cannot create folder: " + ec.message());
    imageio::write_text_file((fs::path(a.out_dir) / "bench.csv").string(), csv.str());
    imageio::write_text_file((fs::path(a.out_dir) / "bench.md").string(), md.str());
  }
  std::printf("\n%s", md.str().c_str());
  return 0;
}

}  // namespace leapcast::app
