// leapcast hwsweep: the accelerator's design space as independent jobs. `plan` writes one command
// line per grid point, `point` renders one point on the cycle model and writes a one-row CSV,
// `merge` gathers the rows into one CSV, a Markdown table and a plot. The plan/point/merge split
// lets any job engine (GNU parallel, a Slurm array) spread the points over machines; the points
// share one prepared phantom in a prep folder, built once under a file lock.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hwsweep_plots.hpp"
#include "leapcast/cost/cost.hpp"
#include "leapcast/hwsweep/hwsweep.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "progress.hpp"
#include "views.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;
using hwsweep::Table;

std::string default_synth_results() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / LEAPCAST_INSTALLED_SYNTH_RESULTS;
    if (fs::is_regular_file(installed, ec)) return installed.lexically_normal().string();
  }
  return LEAPCAST_SYNTH_RESULTS;
}

namespace {

constexpr const char* kManifest = "hwsweep-prep.json";
constexpr int kManifestVersion = 1;

// An advisory lock on a file (flock): shared for readers of the prep folder, exclusive for the
// one job that builds it. Released when the object dies, or by the kernel if the job is killed.
class FileLock {
 public:
  FileLock(const std::string& path, bool exclusive) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path + ": cannot open the lock file: " + std::strerror(errno));
    while (::flock(fd_, exclusive ? LOCK_EX : LOCK_SH) != 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd_);
      throw InputError(path + ": cannot lock: " + std::strerror(err));
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

struct SweepData {
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  std::vector<NamedView> views;
};

std::string phantom_label(const std::string& kind, bool small) {
  return small ? kind + "-small" : kind;
}

nlohmann::json vec_json(glm::dvec3 v) {
  return {v.x, v.y, v.z};
}
glm::dvec3 json_vec(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

// The manifest if the folder holds a finished prep of this phantom; nullopt if it holds none.
// A finished prep of another phantom is an error: jobs must not rebuild a folder others read.
std::optional<nlohmann::json> read_manifest(const fs::path& dir, const std::string& label) {
  const fs::path path = dir / kManifest;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  nlohmann::json m;
  try {
    std::ifstream in(path);
    m = nlohmann::json::parse(in);
    if (m.at("hwsweep_prep").get<int>() != kManifestVersion) {
      throw InputError(path.string() + ": manifest version differs; use a new --prep-dir");
    }
    const std::string held = m.at("phantom").get<std::string>();
    if (held != label) {
      throw InputError(path.string() + ": this prep folder holds the " + held + " phantom, not " +
                       label + "; use another --prep-dir");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": unreadable manifest (" + e.what() + ")");
  }
  return m;
}

SweepData load_prepared(const fs::path& dir, const nlohmann::json& m) {
  SweepData d;
  try {
    d.volume = std::make_shared<const Volume>(
        io::read_volume((dir / m.at("volume").get<std::string>()).string()));
    d.field = std::make_shared<const DistanceField>(
        io::read_distance_field((dir / m.at("distance_field").get<std::string>()).string()));
    for (const nlohmann::json& v : m.at("views")) {
      NamedView nv;
      nv.name = v.at("name").get<std::string>();
      nv.camera.position = json_vec(v.at("position_mm"));
      nv.camera.look_at = json_vec(v.at("look_at_mm"));
      nv.camera.up = json_vec(v.at("up"));
      nv.camera.fov_y_deg = v.at("fov_y_deg").get<double>();
      d.views.push_back(nv);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError((dir / kManifest).string() + ": bad manifest (" + e.what() + ")");
  }
  return d;
}

// The phantom volume, its Ds and its standard views, from the prep folder; the first job to get
// the exclusive lock builds them (phantom, prep::prepare_cached into the folder, manifest last)
// while the others wait, so the prep runs once however many jobs start together. Readers hold a
// shared lock, so the folder never changes under them.
SweepData ensure_prepared(const std::string& prep_dir, const std::string& kind, bool small,
                          bool quiet) {
  const fs::path dir(prep_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(prep_dir + ": cannot create folder: " + ec.message());
  const std::string label = phantom_label(kind, small);
  const std::string lock_path = (dir / ".hwsweep-prep.lock").string();
  {
    FileLock shared(lock_path, false);
    if (auto m = read_manifest(dir, label)) return load_prepared(dir, *m);
  }
  FileLock exclusive(lock_path, true);
  if (auto m = read_manifest(dir, label)) return load_prepared(dir, *m);

  Progress progress(quiet);
  prep::PhantomOptions po;
  po.kind = kind;
  if (small) {
    const glm::ivec3 d = prep::default_phantom_dims(kind);
    po.dims = {d.x / 2, d.y / 2, d.z / 2};
  }
  progress.update("phantom " + label, 0.0);
  const prep::Phantom ph = prep::make_phantom(po);
  progress.finish("phantom " + label);
  const std::string vol_name = label + ".nrrd";
  const std::string vol_path = (dir / vol_name).string();
  io::write_volume(ph.volume, vol_path);
  prep::PrepResult r = prep::prepare_cached(
      vol_path, ph.volume, {}, dir.string(),
      [&](const std::string& s, double f) { progress.update(label + " " + s, f); });
  progress.finish(label + " prep");

  SweepData d;
  d.volume = std::make_shared<const Volume>(ph.volume);
  d.field = std::make_shared<const DistanceField>(std::move(r.field));
  d.views = phantom_views(kind, ph);
  nlohmann::json views = nlohmann::json::array();
  for (const NamedView& v : d.views) {
    views.push_back({{"name", v.name},
                     {"position_mm", vec_json(v.camera.position)},
                     {"look_at_mm", vec_json(v.camera.look_at)},
                     {"up", vec_json(v.camera.up)},
                     {"fov_y_deg", v.camera.fov_y_deg}});
  }
  const nlohmann::json m = {
      {"hwsweep_prep", kManifestVersion},
      {"phantom", label},
      {"volume", vol_name},
      {"distance_field",
       fs::path(prep::cache_paths(vol_path, dir.string()).distance_field).filename().string()},
      {"views", views}};
  imageio::write_text_file((dir / kManifest).string(), m.dump(2) + "\n");
  return d;
}

void check_frame_args(const HwSweepArgs& a) {
  const auto kinds = prep::phantom_kinds();
  if (std::find(kinds.begin(), kinds.end(), a.phantom) == kinds.end()) {
    throw InputError("--phantom: unknown phantom '" + a.phantom + "' (pipe or colon)");
  }
  if (a.size < 8 || a.size > 4096) throw InputError("--size: must be in [8, 4096]");
  if (a.prep_dir.empty()) throw InputError("--prep-dir: must not be empty");
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

int run_plan(const HwSweepArgs& a) {
  check_frame_args(a);
  if (a.out.empty()) throw InputError("hwsweep plan: -o JOBS.txt is required");
  const hwsweep::Grid grid = hwsweep::parse_grid(a.grid);
  hwsweep::PlanSettings s;
  std::error_code ec;
  s.program = a.program.empty() ? fs::read_symlink("/proc/self/exe", ec).string() : a.program;
  if (s.program.empty()) throw InputError("--program: cannot find this executable; give it");
  s.results_dir = fs::absolute(a.results_dir).lexically_normal().string();
  s.common_args = {"--phantom",  a.phantom,
                   "--size",     std::to_string(a.size),
                   "--prep-dir", fs::absolute(a.prep_dir).lexically_normal().string()};
  if (a.small) s.common_args.push_back("--small");
  s.common_args.insert(s.common_args.end(), {"--synth", fs::absolute(a.synth).string()});
  if (!a.views.empty()) s.common_args.insert(s.common_args.end(), {"--views", join(a.views, ",")});
  if (a.backend != "systemc") s.common_args.insert(s.common_args.end(), {"--backend", a.backend});
  const std::vector<std::string> lines = hwsweep::plan_lines(grid, s);
  std::string text;
  int kept = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (a.missing && fs::exists(hwsweep::result_path(s.results_dir, int(i) + 1), ec)) continue;
    text += lines[i] + "\n";
    ++kept;
  }
  if (const fs::path parent = fs::path(a.out).parent_path(); !parent.empty()) {
    fs::create_directories(parent, ec);
  }
  imageio::write_text_file(a.out, text);
  if (a.prep_now) ensure_prepared(s.common_args[5], a.phantom, a.small, a.quiet);
  std::printf("wrote %d of %zu points to %s (results: %s)\n", kept, lines.size(), a.out.c_str(),
              s.results_dir.c_str());
  return 0;
}

int run_point(const HwSweepArgs& a) {
  check_frame_args(a);
  if (a.out.empty()) throw InputError("hwsweep point: -o RESULT.csv is required");
  if (a.id < 1) throw InputError("hwsweep point: --id must be a positive point number");
  const hwsweep::Point point = hwsweep::parse_point(a.assignments);
  const SweepData data = ensure_prepared(a.prep_dir, a.phantom, a.small, a.quiet);
  std::vector<NamedView> views;
  if (a.views.empty()) {
    views = data.views;
  } else {
    for (const std::string& name : a.views) {
      const auto it = std::find_if(data.views.begin(), data.views.end(),
                                   [&](const NamedView& v) { return v.name == name; });
      if (it == data.views.end()) {
        std::vector<std::string> names;
        for (const NamedView& v : data.views) names.push_back(v.name);
        throw InputError("--views: no view '" + name + "' in the " + a.phantom +
                         " phantom (valid: " + join(names, ", ") + ")");
      }
      views.push_back(*it);
    }
  }
  RendererOptions ro;
  ro.threads = a.threads;
  ro.params = hwsweep::backend_params(point);
  auto r = make_renderer(a.backend, ro);
  r->set_volume(data.volume);
  r->set_distance_field(data.field);
  r->set_transfer_function(transfer_function_preset("wall"));
  r->set_lighting(Lighting{});
  r->set_effects(Effects{});
  std::vector<FrameStats> frames;
  for (const NamedView& v : views) frames.push_back(r->render(v.camera, a.size, a.size).stats);

  hwsweep::PointInfo info;
  info.id = a.id;
  info.phantom = phantom_label(a.phantom, a.small);
  info.size = a.size;
  for (const NamedView& v : views) info.views.push_back(v.name);
  info.point = point;
  for (int k = 0; k < 3; ++k) info.dims[k] = data.volume->dims[k];
  try {
    info.synth = cost::load_synth_results(a.synth);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const Table t = hwsweep::summarise(info, frames);
  std::error_code ec;
  if (const fs::path parent = fs::path(a.out).parent_path(); !parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throw InputError(parent.string() + ": cannot create folder: " + ec.message());
  }
  imageio::write_text_file(a.out, hwsweep::to_csv(t));
  const std::string busiest = t.at(0, "busiest_unit");
  std::printf(
      "point %d: %s  %.0f cycles/frame  %.2f fps @ %s MHz  busiest %s %.0f %% (%s)  %.1f uJ/frame  "
      "%.1f B/sample  area %s mm^2  (%s)\n",
      a.id, join(a.assignments, " ").c_str(), t.number(0, "cycles_per_frame"),
      t.number(0, "fps_modelled"), t.at(0, "clock_mhz").c_str(), busiest.c_str(),
      100 * t.number(0, "util." + busiest), t.at(0, "stall_reason").c_str(),
      t.number(0, "energy_per_frame_uj"), t.number(0, "bytes_per_sample"),
      t.at(0, "area_mm2").c_str(), a.out.c_str());
  return 0;
}

int run_merge(const HwSweepArgs& a) {
  if (a.dir.empty()) throw InputError("hwsweep merge: give the results folder");
  if (a.out.empty()) throw InputError("hwsweep merge: -o SWEEP.csv is required");
  if (a.expect < 0) throw InputError("--expect: must be >= 0");
  Table t = hwsweep::merge_dir(a.dir, a.expect);
  if (!a.merge_synth.empty()) {
    std::optional<cost::SynthResults> synth;
    try {
      synth = cost::load_synth_results(a.merge_synth);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    if (!synth) throw InputError("--synth: " + a.merge_synth + " does not exist");
    hwsweep::price_logic(t, *synth);
  }
  imageio::write_text_file(a.out, hwsweep::to_csv(t));
  if (!a.md.empty()) imageio::write_text_file(a.md, hwsweep::to_markdown(t));
  if (!a.plot.empty()) imageio::write_image(sweep_plot(t), a.plot);
  if (!a.util_plot.empty()) imageio::write_image(util_plot(t), a.util_plot);
  if (!a.pareto_area.empty()) {
    bool known = false;
    for (size_t i = 0; i < t.rows.size(); ++i) known = known || has_number(t, i, "area_mm2");
    if (known) {
      imageio::write_image(pareto_plot(t, "area_mm2", "area mm^2"), a.pareto_area);
    } else {
      std::fprintf(stderr,
                   "hwsweep merge: area unknown (the points had no synthesis results), "
                   "no %s written\n",
                   a.pareto_area.c_str());
    }
  }
  if (!a.pareto_energy.empty()) {
    imageio::write_image(pareto_plot(t, "energy_per_frame_uj", "energy per frame uJ"),
                         a.pareto_energy);
  }
  if (!a.roofline.empty()) imageio::write_image(roofline_plot(t), a.roofline);
  size_t best = 0;
  double wall = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    if (t.number(i, "fps_modelled") > t.number(best, "fps_modelled")) best = i;
    if (t.column("sim_wall_s") >= 0) wall += t.number(i, "sim_wall_s");
  }
  std::printf(
      "merged %zu points into %s; fastest: point %s (%s pipelines, %s rays, latency %s, skip %s, "
      "banks %s, ports %s) %.1f fps; simulated for %.0f s in total\n",
      t.rows.size(), a.out.c_str(), t.at(best, "id").c_str(), t.at(best, "pipelines").c_str(),
      t.at(best, "rays_in_flight").c_str(), t.at(best, "mem_latency").c_str(),
      t.at(best, "skip_unit").c_str(), t.at(best, "banks").c_str(), t.at(best, "mem_ports").c_str(),
      t.number(best, "fps_modelled"), wall);
  return 0;
}

}  // namespace

int run_hwsweep(const HwSweepArgs& a) {
  if (a.mode == "plan") return run_plan(a);
  if (a.mode == "point") return run_point(a);
  if (a.mode == "merge") return run_merge(a);
  throw InputError("hwsweep: give plan, point or merge");
}

}  // namespace leapcast::app
