// leapcast fly: planned fly-throughs along the centerline, antegrade and retrograde, with frames,
// per-frame stats, wall coverage and (when ffmpeg is on PATH) a video per direction.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/nav/centerline.hpp"
#include "leapcast/nav/coverage.hpp"
#include "leapcast/nav/flight_plan.hpp"
#include "leapcast/prep/prep.hpp"
#include "nav_session.hpp"
#include "session.hpp"
#include "stats_json.hpp"

namespace leapcast::app {
namespace {

namespace fs = std::filesystem;

bool on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    std::error_code ec;
    if (!dir.empty() && fs::exists(fs::path(dir) / exe, ec)) return true;
  }
  return false;
}

nlohmann::json vec_json(const glm::dvec3& v) {
  return {v.x, v.y, v.z};
}

// Registers p with the output set, so that a failed fly removes it, and returns it as a string.
std::string output(io::OutputSet& outputs, const fs::path& p) {
  outputs.add(p.string());
  return p.string();
}

void check_fly_args(const FlyArgs& a) {
  if (a.direction != "forward" && a.direction != "backward" && a.direction != "both") {
    throw InputError("--direction: expected forward, backward or both, got '" + a.direction + "'");
  }
  if (a.frames < 2 || a.frames > 100000) throw InputError("--frames: expected 2..100000");
}

// The scene with the command line's overrides.
scene::Scene fly_scene(const FlyArgs& a) {
  scene::Scene s = scene::load_scene(a.scene);
  if (!a.backend.empty()) s.backend = a.backend;
  if (!a.size.empty()) {
    const auto wh = parse_dims(a.size, 2, "--size");
    s.width = wh[0];
    s.height = wh[1];
  }
  if (!a.tf.empty()) s.transfer_function = transfer_function_preset(a.tf);
  return s;
}

std::string centerline_csv(const nav::Centerline& line) {
  std::string csv = "index,x_mm,y_mm,z_mm,clearance_mm\n";
  char buf[160];
  for (size_t i = 0; i < line.points_mm.size(); ++i) {
    const glm::dvec3 p = line.points_mm[i];
    std::snprintf(buf, sizeof buf, "%zu,%.3f,%.3f,%.3f,%.3f\n", i, p.x, p.y, p.z,
                  line.clearance_mm[i]);
    csv += buf;
  }
  return csv;
}

// Everything the legs share: what they render, where they write, and the coverage and cameras
// they add up for the missed regions.
struct Flight {
  const FlyArgs& a;
  const scene::Scene& s;
  Renderer& renderer;
  io::OutputSet& outputs;
  nav::WallCoverage& coverage;
  std::vector<Camera> all_cams;
  std::vector<std::pair<std::string, int>> cam_ids;  // direction and frame of each of all_cams
};

// One direction's frames, stats (JSON and CSV) and video; returns its summary entry.
nlohmann::json fly_leg(Flight& fl, const nav::Centerline& line, const std::string& leg,
                       bool reverse, Progress& progress) {
  const FlyArgs& a = fl.a;
  const int cov = a.coverage_size;
  nav::FlightOptions fo;
  fo.frames = a.frames;
  fo.reverse = reverse;
  fo.fov_y_deg = fl.s.camera.fov_y_deg;
  const std::vector<Camera> cams = nav::plan_flight(line.points_mm, fo);
  const fs::path dir = fs::path(a.out_dir) / leg;
  fl.outputs.folder(dir.string());
  nlohmann::json frames = nlohmann::json::array();
  std::string csv =
      "frame,ms,rays,iterations,samples,leaps,rays_hit,mean_leaps_per_ray,mean_empty_vox,"
      "coverage\n";
  double render_ms = 0.0;
  const auto leg_start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < cams.size(); ++i) {
    const Frame f = fl.renderer.render(cams[i], fl.s.width, fl.s.height);
    render_ms += f.stats.ms;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu.png", i);
    imageio::write_image(f.image, output(fl.outputs, dir / name));
    if (cov > 0) fl.coverage.add_view(cams[i], cov, cov);
    const double seen = fl.coverage.seen_fraction();
    nlohmann::json j = stats_to_json(f.stats);
    j["frame"] = i;
    j["position_mm"] = vec_json(cams[i].position);
    j["coverage"] = seen;
    frames.push_back(j);
    char row[320];
    std::snprintf(row, sizeof row, "%zu,%.3f,%llu,%llu,%llu,%llu,%llu,%.4f,%.3f,%.5f\n", i,
                  f.stats.ms, (unsigned long long)f.stats.rays,
                  (unsigned long long)f.stats.iterations, (unsigned long long)f.stats.samples,
                  (unsigned long long)f.stats.leaps, (unsigned long long)f.stats.rays_hit,
                  f.stats.mean_leaps_per_ray(), f.stats.mean_empty_vox(), seen);
    csv += row;
    progress.update("fly " + leg, double(i + 1) / double(cams.size()));
    fl.all_cams.push_back(cams[i]);
    fl.cam_ids.push_back({leg, int(i)});
  }
  progress.finish("fly " + leg);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - leg_start).count();
  imageio::write_text_file(output(fl.outputs, dir / "stats.json"), frames.dump(1) + "\n");
  imageio::write_text_file(output(fl.outputs, dir / "stats.csv"), csv);
  const double fps = render_ms > 0 ? 1000.0 * double(cams.size()) / render_ms : 0.0;
  std::printf("%s: %zu frames %dx%d on %s: %.2f fps rendering (%.2f fps with coverage and PNG)\n",
              leg.c_str(), cams.size(), fl.s.width, fl.s.height, fl.renderer.name().c_str(), fps,
              double(cams.size()) / wall_s);
  const nlohmann::json summary = {{"frames", cams.size()},
                                  {"render_fps", fps},
                                  {"wall_fps", double(cams.size()) / wall_s},
                                  {"coverage_after", fl.coverage.seen_fraction()}};
  if (cov > 0)
    std::printf("coverage after %s: %.1f %%\n", leg.c_str(), 100.0 * fl.coverage.seen_fraction());
  if (on_path("ffmpeg")) {
    const std::string cmd = "ffmpeg -loglevel error -y -framerate 25 -i '" +
                            (dir / "frame_%05d.png").string() +
                            "' -pix_fmt yuv420p -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' '" +
                            output(fl.outputs, fs::path(a.out_dir) / (leg + ".mp4")) + "'";
    if (std::system(cmd.c_str()) != 0)
      std::fprintf(stderr, "leapcast: ffmpeg failed for %s\n", leg.c_str());
  }
  return summary;
}

// The wall no frame saw: the regions of at least --min-region mm^2, each with the frame that came
// closest to seeing it, and the coverage overviews along y and z.
void report_missed(Flight& fl, nlohmann::json& summary) {
  summary["coverage"] = fl.coverage.seen_fraction();
  nlohmann::json regions = nlohmann::json::array();
  for (const nav::MissedRegion& r : fl.coverage.missed_regions(fl.all_cams, fl.a.min_region_mm2)) {
    nlohmann::json j = {
        {"area_mm2", r.area_mm2}, {"faces", r.faces}, {"centroid_mm", vec_json(r.centroid_mm)}};
    if (r.frame >= 0) {
      j["seen_from"] = {{"direction", fl.cam_ids[size_t(r.frame)].first},
                        {"frame", fl.cam_ids[size_t(r.frame)].second},
                        {"look_dir", vec_json(r.look_dir)},
                        {"distance_mm", r.distance_mm}};
    }
    regions.push_back(j);
  }
  summary["missed_regions"] = regions;
  std::printf("missed regions >= %.0f mm^2: %zu\n", fl.a.min_region_mm2, regions.size());
  for (int axis = 1; axis <= 2; ++axis) {
    const std::string name = std::string("coverage_") + (axis == 1 ? "y" : "z") + ".png";
    imageio::write_image(fl.coverage.overview(axis),
                         output(fl.outputs, fs::path(fl.a.out_dir) / name));
  }
}

}  // namespace

int run_fly(const FlyArgs& a) {
  check_fly_args(a);
  const scene::Scene s = fly_scene(a);
  const RendererOptions options = renderer_options(a.threads, a.params);
  auto renderer = make_renderer(s.backend, options);

  Progress progress(a.quiet);
  const LoadedScene loaded = load_nav_scene(s, progress, a.threads);
  configure_renderer(*renderer, loaded, options.params);
  const glm::dvec3 origin = loaded.volume->origin_mm;

  nav::CenterlineOptions co;
  co.min_clearance_mm = a.clearance_mm;
  progress.update("centerline", 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  const nav::Centerline line = nav::extract_centerline(*loaded.field, origin, co);
  const double centerline_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  progress.finish("centerline");
  std::printf("centerline: %.1f mm, %zu points, min clearance %.2f mm, %.0f ms\n", line.length_mm,
              line.points_mm.size(), line.min_clearance_mm, centerline_ms);

  // A fly that fails part-way leaves none of the folders and files it created.
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  imageio::write_text_file(output(outputs, fs::path(a.out_dir) / "centerline.csv"),
                           centerline_csv(line));

  std::vector<std::pair<std::string, bool>> legs;
  if (a.direction != "backward") legs.push_back({"forward", false});
  if (a.direction != "forward") legs.push_back({"backward", true});

  nav::WallCoverage coverage(loaded.field, origin);
  nlohmann::json summary;
  summary["scene"] = a.scene;
  summary["backend"] = renderer->name();
  summary["size"] = {s.width, s.height};
  summary["centerline"] = {{"length_mm", line.length_mm},
                           {"points", line.points_mm.size()},
                           {"min_clearance_mm", line.min_clearance_mm},
                           {"ms", centerline_ms}};
  summary["wall_area_mm2"] = coverage.total_area_mm2();
  Flight fl{a, s, *renderer, outputs, coverage, {}, {}};
  for (const auto& [leg, reverse] : legs) summary[leg] = fly_leg(fl, line, leg, reverse, progress);
  if (a.coverage_size > 0) report_missed(fl, summary);
  imageio::write_text_file(output(outputs, fs::path(a.out_dir) / "fly.json"),
                           summary.dump(2) + "\n");
  outputs.keep();
  return 0;
}

}  // namespace leapcast::app
