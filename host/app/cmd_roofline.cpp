// leapcast bench --roofline: this machine's limits (host/perf) beside what a software frame asks
// of them, so that a frame's time can be read against the bound that holds it. A benchmark: it
// prints figures and asserts nothing about time.
//
// The frame's demand comes from the walk's own counters (walk.* in the stats): its vector trips,
// and how many of them read a cell distance, classified a dense cell, or shaded. Each kind of trip
// issues a fixed number of hardware gathers, read off packet_walk.cpp and leap_packet.cpp: every
// table read is Gather64, two hardware gathers of Lanes(int64) elements each.
//  - lossless walk trip: the 8 corner records (16); a trip with an open lane adds the cell
//    distance (2); a dense one the alpha pair (2); a shading one the {r, g} pairs, the blue pair
//    and, with Phong, the specular pair (6 + 2);
//  - pure walk trip: the cell maximum (2); dense: the corners and the alpha pair (18); shading as
//    above;
//  - leap-kernel trip (before the walk): the cell distance (2).
// The rare 32-bit Ds gather deep in empty space is not counted.
// On AVX-512 the walk now serves most of these reads with per-lane loads instead of gathers (the
// cell register's reloads, the LUT, the specular table, the cell distance, the cell maximum:
// walk_step-inl.h). The demand still counts each as the gathers it replaced, the same 64-bit
// words of 8 lanes, so the bound prices the same reads at the gather rate whichever instruction
// serves them, and stays comparable with earlier runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/perf/roofline_probe.hpp"
#include "leapcast/renderer.hpp"
#include "stats_json.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace {

struct Demand {
  std::string method;
  double median_ms = 0;
  double rays = 0, samples = 0, iterations = 0;
  double trips = 0, leap_trips = 0, lanes = 0;
  double gathers = 0;  // hardware gather instructions
};

Demand measure(Renderer& r, LeapMode mode, const Camera& cam, int size, int frames) {
  Effects e;
  e.leap = mode;
  r.set_effects(e);
  std::vector<double> ms;
  Frame f;
  for (int i = 0; i < frames + 1; ++i) {  // the first frame builds the per-TF tables
    f = r.render(cam, size, size);
    if (i > 0) ms.push_back(f.stats.ms);
  }
  std::sort(ms.begin(), ms.end());
  Demand d;
  d.method = to_string(mode);
  d.median_ms = ms[ms.size() / 2];
  d.rays = double(f.stats.rays);
  d.samples = double(f.stats.samples);
  d.iterations = double(f.stats.iterations);
  d.lanes = counter(f.stats, "walk.lanes");
  d.trips = counter(f.stats, "walk.trips");
  d.leap_trips = counter(f.stats, "walk.leap_trips");
  if (d.trips == 0) {
    throw InputError(
        "--roofline: the frame did not take the packet walk (walk.trips is 0); "
        "remove --param walk=off");
  }
  const double open = counter(f.stats, "walk.trips_open"),
               dense = counter(f.stats, "walk.trips_dense"),
               shade = counter(f.stats, "walk.trips_shade");
  // The corner reads as the walk issued them: a vector of eight corner gathers per half of a
  // trip's lanes, fewer where the cell register held a lane's cell.
  const double corners = 8.0 * counter(f.stats, "walk.corner_vectors");
  const double shade_gathers = 6.0 + (e.shading == Shading::kPhong ? 2.0 : 0.0);
  if (mode == LeapMode::kLossless) {
    d.gathers = corners + 2.0 * open + 2.0 * dense + shade_gathers * shade + 2.0 * d.leap_trips;
  } else {
    d.gathers = 2.0 * d.trips + corners + 2.0 * dense + shade_gathers * shade;
  }
  return d;
}

}  // namespace

int run_bench_roofline(const BenchArgs& a) {
  if (a.frames < 1 || a.frames > 1000) throw InputError("--frames: must be in [1, 1000]");
  // The last of --sizes and --threads: by default 512 and 2, the frame.
  if (a.sizes.empty() || a.threads.empty()) throw InputError("--roofline: no size or thread count");
  const int size = parse_dims(a.sizes.back() + "x" + a.sizes.back(), 2, "--sizes")[0];
  const int threads = a.threads.back();
  if (threads < 1 || threads > 256) throw InputError("--threads: must be in [1, 256]");
  if (!a.backend.empty() && a.backend != "software") {
    throw InputError("--backend: the roofline prices the software walk; only 'software' applies");
  }
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  Progress progress(a.quiet);

  // The machine first, while nothing else of ours runs.
  progress.update("probe", 0.0);
  perf::ProbeOptions po;
  po.threads = threads;
  const perf::MachineLimits m = perf::probe_machine(po);
  progress.finish("probe");

  const PreparedPhantom pp = prepare_phantom("colon", a.small, 0, progress);
  const NamedView view = phantom_views("colon", pp.phantom)[1];  // colon_b, mid-length
  auto r = make_renderer("software", renderer_options(threads, a.params));
  r->set_volume(pp.volume);
  r->set_distance_field(pp.field);
  r->set_transfer_function(transfer_function_preset("wall"));
  r->set_lighting(Lighting{});
  const Demand demands[2] = {measure(*r, LeapMode::kLossless, view.camera, size, a.frames),
                             measure(*r, LeapMode::kPure, view.camera, size, a.frames)};

  // The bounds: every gather at the ceiling (all threads, every address in L1), every gather at
  // the rate of random addresses in memory (the floor), every gathered byte from memory at the
  // streaming rate (an upper bound on traffic: most hit the caches), and the arithmetic a trip
  // could afford before the FMA peak would bind.
  const double cache_rate = m.gathers_per_s_all;
  const double mem_rate = m.gather.empty() ? 0.0 : m.gather.back().gathers_per_s * threads;
  const double bytes_per_gather = double(m.gather_elements) * 8.0;
  std::ostringstream md, csv;
  char line[512];
  md << "# Roofline: colon " << pp.volume->dims.x << "x" << pp.volume->dims.y << "x"
     << pp.volume->dims.z << ", view " << view.name << ", " << size << "x" << size << ", "
     << threads << " threads\n\n";
  std::snprintf(line, sizeof line,
                "Machine (%s, %zu float lanes, gathers of %zu x 64-bit): stream %.1f GB/s on 1 "
                "thread, %.1f GB/s on %d; FMA peak %.1f GFLOP/s per thread; gathers per thread:",
                m.target.c_str(), m.float_lanes, m.gather_elements, m.stream_gbs_1t,
                m.stream_gbs_all, threads, m.fma_gflops_1t);
  md << line;
  for (const perf::GatherLevel& g : m.gather) {
    std::snprintf(line, sizeof line, " %.0f KiB %.2f ns;", double(g.table_bytes) / 1024.0,
                  g.ns_per_gather);
    md << line;
  }
  std::snprintf(line, sizeof line, " %d threads, L1-resident: %.0f M gathers/s.\n\n", threads,
                cache_rate / 1e6);
  md << line;
  md << "| method | frame ms | rays/s per core | samples/s per core | lane use | gathers / "
        "sample | gathered B / sample | gather bound ms (L1) | ratio | gather bound ms "
        "(memory) | byte bound ms | vector FMAs per trip at the peak |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  csv << "method,size,threads,frame_ms,rays_per_s_core,samples_per_s_core,trips,leap_trips,"
         "lane_use,gathers,gathers_per_sample,bytes_per_sample,gather_bound_l1_ms,ratio,"
         "gather_bound_memory_ms,byte_bound_ms,fmas_per_trip_at_peak\n";
  for (const Demand& d : demands) {
    const double s = d.median_ms / 1e3;
    const double core_s = s * threads;
    const double lane_use = d.iterations / ((d.trips + d.leap_trips) * d.lanes);
    const double bytes = d.gathers * bytes_per_gather;
    const double cache_ms = d.gathers / cache_rate * 1e3;
    const double mem_ms = mem_rate > 0 ? d.gathers / mem_rate * 1e3 : 0.0;
    const double byte_ms = bytes / (m.stream_gbs_all * 1e9) * 1e3;
    // FMAs of `float_lanes` lanes one thread could issue in the frame's core time, per trip.
    const double fmas =
        core_s * m.fma_gflops_1t * 1e9 / (2.0 * double(m.float_lanes)) / (d.trips + d.leap_trips);
    std::snprintf(line, sizeof line,
                  "| %s | %.2f | %.3g | %.3g | %.2f | %.1f | %.0f | %.2f | %.2fx | %.2f | %.2f | "
                  "%.0f |\n",
                  d.method.c_str(), d.median_ms, d.rays / core_s, d.samples / core_s, lane_use,
                  d.gathers / d.samples, bytes / d.samples, cache_ms, d.median_ms / cache_ms,
                  mem_ms, byte_ms, fmas);
    md << line;
    std::snprintf(
        line, sizeof line,
        "%s,%d,%d,%.3f,%.4g,%.4g,%.0f,%.0f,%.4f,%.0f,%.3f,%.1f,%.3f,%.3f,%.3f,%.3f,%.1f\n",
        d.method.c_str(), size, threads, d.median_ms, d.rays / core_s, d.samples / core_s, d.trips,
        d.leap_trips, lane_use, d.gathers, d.gathers / d.samples, bytes / d.samples, cache_ms,
        d.median_ms / cache_ms, mem_ms, byte_ms, fmas);
    csv << line;
  }
  md << "\nratio = frame time / gather bound at the L1 rate, the ceiling (1.00x would be at it). "
        "Medians of "
     << a.frames << " frames after one warm-up frame.\n";
  std::fputs(md.str().c_str(), stdout);
  if (!a.out_dir.empty()) {
    io::write_file((std::filesystem::path(a.out_dir) / "roofline.md").string(), md.str());
    io::write_file((std::filesystem::path(a.out_dir) / "roofline.csv").string(), csv.str());
  }
  outputs.keep();
  return 0;
}

}  // namespace leapcast::app
