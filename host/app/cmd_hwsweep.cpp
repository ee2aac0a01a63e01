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
#include "leapcast/accuracy/plot.hpp"
#include "leapcast/cost/cost.hpp"
#include "leapcast/hwsweep/hwsweep.hpp"
#include "leapcast/imageio/draw.hpp"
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

// ---- the plot: modelled fps against pipelines, one line per rays-in-flight value, one panel per
// memory latency (columns) and per skip unit / banks / ports setting (rows).

using imageio::Rgb;
using imageio::text_width;

void label(Image& img, int x, int y, const std::string& s, Rgb c, int scale = 2) {
  imageio::draw_text(img, x, y, s, c, scale);
}

void fill_rect(Image& img, int x, int y, int w, int h, Rgb c) {
  for (int dy = 0; dy < h; ++dy)
    for (int dx = 0; dx < w; ++dx) imageio::put_pixel(img, x + dx, y + dy, c);
}

std::vector<std::string> sorted_values(const Table& t, const std::string& col) {
  std::vector<std::string> v;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    if (std::find(v.begin(), v.end(), t.at(i, col)) == v.end()) v.push_back(t.at(i, col));
  }
  std::sort(v.begin(), v.end(), [](const std::string& x, const std::string& y) {
    const bool nx = !x.empty() && std::isdigit(static_cast<unsigned char>(x[0]));
    const bool ny = !y.empty() && std::isdigit(static_cast<unsigned char>(y[0]));
    if (nx && ny) return std::stod(x) < std::stod(y);
    if (nx != ny) return nx;
    return x > y;  // "on" before "off"
  });
  return v;
}

double nice_step(double range) {
  const double raw = range / 5;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

Image sweep_plot(const Table& t) {
  // Panel columns: the memory latency, or if it is fixed the first other knob that varies; panel
  // rows: every combination of the remaining knobs.
  std::string col_knob = "mem_latency";
  for (const char* k : {"mem_latency", "banks", "mem_ports", "skip_unit"}) {
    if (sorted_values(t, k).size() > 1) {
      col_knob = k;
      break;
    }
  }
  std::vector<std::string> row_knobs;
  for (const char* k : {"skip_unit", "banks", "mem_ports", "mem_latency"})
    if (k != col_knob) row_knobs.push_back(k);
  const std::vector<std::string> lats = sorted_values(t, col_knob);
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  const std::vector<std::string> rays = sorted_values(t, "rays_in_flight");
  std::vector<std::string> rows{""};
  for (const std::string& k : row_knobs) {
    std::vector<std::string> next;
    for (const std::string& r : rows)
      for (const std::string& v : sorted_values(t, k)) next.push_back(r + "|" + v);
    rows = next;
  }
  const auto row_key = [&](size_t i) {
    std::string key;
    for (const std::string& k : row_knobs) key += "|" + t.at(i, k);
    return key;
  };
  // Keep only panel rows that hold points.
  std::vector<std::string> used;
  for (const std::string& r : rows) {
    for (size_t i = 0; i < t.rows.size(); ++i) {
      if (row_key(i) == r) {
        used.push_back(r);
        break;
      }
    }
  }
  rows = used;

  double y_max = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) y_max = std::max(y_max, t.number(i, "fps_modelled"));
  const double step = nice_step(std::max(y_max, 1e-3));
  const double y_top = std::ceil(y_max / step) * step;

  // Panel titles name the knobs that vary between panels; the fixed ones go in the subtitle.
  const std::vector<std::pair<std::string, std::string>> knobs = {{"mem_latency", "latency"},
                                                                  {"skip_unit", "skip"},
                                                                  {"banks", "banks"},
                                                                  {"mem_ports", "ports"}};
  std::string fixed_knobs;
  std::set<std::string> varying;
  for (const auto& [col, name] : knobs) {
    const auto v = sorted_values(t, col);
    if (v.size() > 1) {
      varying.insert(col);
    } else {
      fixed_knobs += (fixed_knobs.empty() ? "" : ", ") + name + " " + v[0];
    }
  }
  const auto panel_title = [&](size_t i) {
    std::string s;
    for (const auto& [col, name] : knobs) {
      if (varying.count(col)) s += (s.empty() ? "" : "  ") + name + " " + t.at(i, col);
    }
    return s.empty() ? std::string("all points") : s;
  };

  const int pw = 300, ph = 200;         // plot area of a panel
  const int pl = 70, pt = 50, pb = 50;  // panel margins: left (y ticks), top (title), bottom
  const int panel_w = pl + pw + 30, panel_h = pt + ph + pb;
  const int title_h = 60, legend_w = 190;
  const std::string title = "Modelled fps at " + t.at(0, "clock_mhz") + " MHz, " +
                            t.at(0, "phantom") + " " + t.at(0, "size") + "x" + t.at(0, "size") +
                            ", mean of " + t.at(0, "frames") + " view(s)";
  const std::string subtitle = fixed_knobs.empty() ? std::string() : "all panels: " + fixed_knobs;
  const int width = std::max({int(lats.size()) * panel_w + legend_w + 10, text_width(title, 2) + 24,
                              text_width(subtitle, 2) + 24});
  const int height = title_h + int(rows.size()) * panel_h + 10;
  Image img(width, height);
  std::fill(img.rgba.begin(), img.rgba.end(), uint8_t(255));
  const Rgb black{0, 0, 0}, grey{215, 215, 215}, dark{90, 90, 90};
  label(img, 12, 12, title, black, 2);
  label(img, 12, 36, subtitle, dark, 2);

  for (size_t ci = 0; ci < lats.size(); ++ci) {
    for (size_t ri = 0; ri < rows.size(); ++ri) {
      const int ox = int(ci) * panel_w + pl, oy = title_h + int(ri) * panel_h + pt;
      const std::string& rk = rows[ri];
      size_t first = 0;
      while (first < t.rows.size() && (t.at(first, col_knob) != lats[ci] || row_key(first) != rk))
        ++first;
      if (first == t.rows.size()) continue;
      label(img, ox, oy - 42, panel_title(first), black, 2);
      const auto sx = [&](size_t k) { return ox + int((k + 0.5) * pw / double(pipes.size())); };
      const auto sy = [&](double v) { return oy + ph - int(std::lround(v / y_top * ph)); };
      for (double v = 0; v <= y_top + 1e-9; v += step) {
        imageio::draw_line(img, ox, sy(v), ox + pw, sy(v), grey);
        char buf[32];
        std::snprintf(buf, sizeof buf, step < 1 ? "%.1f" : "%.0f", v);
        label(img, ox - 10 - text_width(buf, 1) * 2, sy(v) - 6, buf, dark, 2);
      }
      imageio::draw_line(img, ox, oy, ox, oy + ph, black);
      imageio::draw_line(img, ox, oy + ph, ox + pw, oy + ph, black);
      label(img, ox - 52, oy - 28, "fps", dark, 2);
      for (size_t k = 0; k < pipes.size(); ++k) {
        imageio::draw_line(img, sx(k), oy + ph, sx(k), oy + ph + 5, black);
        label(img, sx(k) - text_width(pipes[k], 2) / 2, oy + ph + 10, pipes[k], black, 2);
      }
      label(img, ox + pw / 2 - text_width("pipelines", 2) / 2, oy + ph + 30, "pipelines", dark, 2);
      for (size_t s = 0; s < rays.size(); ++s) {
        const Rgb c = accuracy::series_colour(int(s));
        int px = -1, py = -1;
        for (size_t k = 0; k < pipes.size(); ++k) {
          for (size_t i = 0; i < t.rows.size(); ++i) {
            if (t.at(i, col_knob) != lats[ci] || row_key(i) != rk ||
                t.at(i, "pipelines") != pipes[k] || t.at(i, "rays_in_flight") != rays[s])
              continue;
            const int x = sx(k), y = sy(t.number(i, "fps_modelled"));
            if (px >= 0) imageio::draw_line(img, px, py, x, y, c, 2);
            fill_rect(img, x - 3, y - 3, 7, 7, c);
            px = x;
            py = y;
          }
        }
      }
    }
  }
  const int lx = int(lats.size()) * panel_w + 10, ly = title_h + pt;
  label(img, lx, ly, "rays in flight", black, 2);
  for (size_t s = 0; s < rays.size(); ++s) {
    const int y = ly + 28 + int(s) * 24;
    const Rgb c = accuracy::series_colour(int(s));
    imageio::draw_line(img, lx, y + 6, lx + 30, y + 6, c, 2);
    fill_rect(img, lx + 12, y + 3, 7, 7, c);
    label(img, lx + 40, y, rays[s], black, 2);
  }
  return img;
}

// ---- the utilisation map: one column per point, one row per pipeline unit, shaded from white
// (idle) to dark blue (busy every cycle). Columns are sorted by pipelines, then rays in flight,
// latency, skip unit, banks and ports, so the bottleneck's move from the datapath units to the
// shared voxel port reads left to right.

Rgb util_colour(double u) {
  const double x = std::clamp(u, 0.0, 1.0);
  const auto mix = [x](int lo, int hi) { return uint8_t(std::lround(lo + x * (hi - lo))); };
  return {mix(255, 20), mix(255, 50), mix(255, 140)};
}

Image util_plot(const Table& t) {
  std::vector<std::string> units;
  for (const std::string& h : t.header)
    if (h.rfind("util.", 0) == 0) units.push_back(h);
  if (units.empty()) throw InputError("hwsweep merge: the points have no util.* columns");
  const std::vector<std::string> keys = {"pipelines", "rays_in_flight", "mem_latency",
                                         "skip_unit", "banks",          "mem_ports"};
  std::vector<std::vector<std::string>> order;
  for (const std::string& k : keys) order.push_back(sorted_values(t, k));
  // Each row's position in every knob's order, computed once for the sort.
  std::vector<std::vector<size_t>> rank(t.rows.size());
  for (size_t row = 0; row < t.rows.size(); ++row) {
    for (size_t k = 0; k < keys.size(); ++k)
      rank[row].push_back(size_t(std::find(order[k].begin(), order[k].end(), t.at(row, keys[k])) -
                                 order[k].begin()));
  }
  std::vector<size_t> cols(t.rows.size());
  for (size_t i = 0; i < cols.size(); ++i) cols[i] = i;
  std::stable_sort(cols.begin(), cols.end(), [&](size_t a, size_t b) { return rank[a] < rank[b]; });

  int label_w = 0;
  for (const std::string& u : units) label_w = std::max(label_w, text_width(u.substr(5), 2));
  const int cw = std::clamp(900 / std::max<int>(1, int(cols.size())), 4, 40), ch = 24;
  const int ox = label_w + 24, oy = 70, map_w = cw * int(cols.size());
  const int map_h = ch * int(units.size());
  const std::string title = "Unit utilisation per design point, " + t.at(0, "phantom") + " " +
                            t.at(0, "size") + "x" + t.at(0, "size");
  const std::string caption =
      "columns: points by pipelines, then rays in flight, latency, skip, banks, ports";
  const int bar_x = ox + map_w + 30;
  const std::string subtitle =
      "units: share of cycles issuing (per pipeline); vox_mem, ds_mem: share of read slots used";
  const int width = std::max({bar_x + 110, text_width(title, 2) + 24, text_width(caption, 2) + 24,
                              text_width(subtitle, 2) + 24});
  const int height = oy + map_h + 80;
  Image img(width, height);
  std::fill(img.rgba.begin(), img.rgba.end(), uint8_t(255));
  const Rgb black{0, 0, 0}, dark{90, 90, 90};
  label(img, 12, 12, title, black, 2);
  label(img, 12, 36, subtitle, dark, 2);

  for (size_t u = 0; u < units.size(); ++u) {
    const int y = oy + int(u) * ch;
    label(img, ox - 12 - text_width(units[u].substr(5), 2), y + ch / 2 - 7, units[u].substr(5),
          black, 2);
    for (size_t c = 0; c < cols.size(); ++c) {
      fill_rect(img, ox + int(c) * cw, y, cw, ch - 1, util_colour(t.number(cols[c], units[u])));
    }
  }
  // Pipeline groups: a separator and the count under each group.
  size_t start = 0;
  for (size_t c = 1; c <= cols.size(); ++c) {
    if (c < cols.size() && t.at(cols[c], "pipelines") == t.at(cols[start], "pipelines")) continue;
    const int x0 = ox + int(start) * cw, x1 = ox + int(c) * cw;
    if (c < cols.size()) imageio::draw_line(img, x1, oy - 4, x1, oy + map_h + 4, black, 2);
    const std::string p = t.at(cols[start], "pipelines") + " pipe";
    label(img, (x0 + x1) / 2 - text_width(p, 2) / 2, oy + map_h + 10, p, black, 2);
    start = c;
  }
  label(img, 12, oy + map_h + 40, caption, dark, 2);
  // Colour bar.
  for (int k = 0; k < map_h; ++k) {
    fill_rect(img, bar_x, oy + k, 20, 1, util_colour(1.0 - double(k) / std::max(1, map_h - 1)));
  }
  label(img, bar_x + 28, oy - 6, "100%", black, 2);
  label(img, bar_x + 28, oy + map_h / 2 - 7, "50%", black, 2);
  label(img, bar_x + 28, oy + map_h - 14, "0%", black, 2);
  return img;
}

// ---- Pareto plots: modelled fps against a cost (area or energy per frame), one colour per
// pipeline count, an outline for points without the skip unit, and the front of the points no
// other point beats on both.

bool has_number(const Table& t, size_t row, const std::string& col) {
  if (t.column(col) < 0) return false;
  const std::string& s = t.at(row, col);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

Image pareto_plot(const Table& t, const std::string& cost_col, const std::string& cost_label) {
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  std::vector<accuracy::PlotPoint> pts;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    if (!has_number(t, i, cost_col)) continue;
    accuracy::PlotPoint p;
    p.x = t.number(i, cost_col);
    p.y = t.number(i, "fps_modelled");
    p.series = int(std::find(pipes.begin(), pipes.end(), t.at(i, "pipelines")) - pipes.begin());
    p.outline = t.at(i, "skip_unit") == "off";
    if (p.x > 0) pts.push_back(p);
  }
  if (pts.empty()) {
    throw InputError("hwsweep merge: no point has a number in " + cost_col +
                     (cost_col == "area_mm2" ? " (no synthesis results: area unknown)" : ""));
  }
  std::vector<accuracy::PlotPoint> front = pts;
  std::sort(front.begin(), front.end(),
            [](const auto& a, const auto& b) { return a.x != b.x ? a.x < b.x : a.y > b.y; });
  std::vector<accuracy::PlotPoint> kept;
  for (const auto& p : front)
    if (kept.empty() || p.y > kept.back().y) kept.push_back(p);
  accuracy::PlotSpec spec;
  spec.log_x = true;
  spec.line = kept;
  spec.width = 900;
  spec.title = "fps against " + cost_label + ", " + t.at(0, "phantom") + " " + t.at(0, "size") +
               "x" + t.at(0, "size");
  spec.x_label = cost_label + " (log)";
  spec.y_label = "fps at " + t.at(0, "clock_mhz") + " MHz";
  for (const std::string& p : pipes) spec.legend.push_back(p + " pipelines");
  spec.marker_shapes = true;
  spec.outline_label = "skip unit off";
  return accuracy::plot(pts, spec);
}

// ---- The roofline: samples per second against voxel-port bytes per sample, log-log. Each
// point's roofs are its voxel port's peak bandwidth (a diagonal, samples/s = bandwidth / bytes
// per sample) and its pipelines' issue rate (a horizontal line); a point sits under both.

Image roofline_plot(const Table& t) {
  struct Pt {
    double x, y, bw, issue;
    int series;
  };
  const std::vector<std::string> pipes = sorted_values(t, "pipelines");
  std::vector<Pt> pts;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double x = t.number(i, "vox_bytes_per_sample"), y = t.number(i, "samples_per_s");
    if (x <= 0 || y <= 0) continue;
    pts.push_back(
        {x, y, t.number(i, "vox_port_peak_gbs") * 1e9, t.number(i, "issue_roof_samples_per_s"),
         int(std::find(pipes.begin(), pipes.end(), t.at(i, "pipelines")) - pipes.begin())});
  }
  if (pts.empty()) throw InputError("hwsweep merge: no point read the voxel memory");
  double x_lo = 1e30, x_hi = 0, y_lo = 1e30, y_hi = 0;
  for (const Pt& p : pts) {
    x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x);
    y_lo = std::min(y_lo, p.y), y_hi = std::max({y_hi, p.y, p.issue});
  }
  const double lx0 = std::floor(std::log10(x_lo / 2)), lx1 = std::ceil(std::log10(x_hi * 2));
  const double ly0 = std::floor(std::log10(y_lo / 2)), ly1 = std::ceil(std::log10(y_hi * 2));
  const int left = 110, top = 60, pw = 640, ph = 420, legend_w = 230;
  Image img(left + pw + legend_w, top + ph + 70);
  std::fill(img.rgba.begin(), img.rgba.end(), uint8_t(255));
  const Rgb black{0, 0, 0}, grey{215, 215, 215}, dark{90, 90, 90};
  const auto sx = [&](double x) {
    return left + int(std::lround((std::log10(x) - lx0) / (lx1 - lx0) * pw));
  };
  const auto sy = [&](double y) {
    return top + ph - int(std::lround((std::log10(y) - ly0) / (ly1 - ly0) * ph));
  };
  const auto inside = [&](int x, int y) {
    return x >= left && x <= left + pw && y >= top && y <= top + ph;
  };
  for (double d = lx0; d <= lx1 + 1e-9; ++d) {
    const int x = sx(std::pow(10.0, d));
    imageio::draw_line(img, x, top, x, top + ph, grey);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", std::pow(10.0, d));
    label(img, x - text_width(buf, 2) / 2, top + ph + 10, buf, dark, 2);
  }
  for (double d = ly0; d <= ly1 + 1e-9; ++d) {
    const int y = sy(std::pow(10.0, d));
    imageio::draw_line(img, left, y, left + pw, y, grey);
    char buf[32];
    std::snprintf(buf, sizeof buf, "1e%.0f", d);
    label(img, left - 12 - text_width(buf, 2), y - 7, buf, dark, 2);
  }
  imageio::draw_line(img, left, top, left, top + ph, black);
  imageio::draw_line(img, left, top + ph, left + pw, top + ph, black);
  // The roofs, once per distinct value: each port peak as a grey diagonal labelled with its
  // bandwidth, each issue rate as a horizontal line in the colour of its pipeline count.
  std::set<long> drawn_bw, drawn_issue;
  for (const Pt& p : pts) {
    if (p.bw > 0 && drawn_bw.insert(std::lround(p.bw / 1e6)).second) {
      int px = -1, py = -1, lx = -1, ly = -1;
      for (int k = 0; k <= 400; ++k) {
        const double x = std::pow(10.0, lx0 + (lx1 - lx0) * k / 400.0);
        const int X = sx(x), Y = sy(p.bw / x);
        if (px >= 0 && inside(X, Y) && inside(px, py)) {
          imageio::draw_line(img, px, py, X, Y, dark, 2);
          lx = X, ly = Y;
        }
        px = X, py = Y;
      }
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.1f GB/s", p.bw / 1e9);
      if (lx >= 0) label(img, lx - text_width(buf, 2) - 4, ly - 20, buf, dark, 2);
    }
    if (p.issue > 0 && drawn_issue.insert(std::lround(p.issue / 1e3)).second) {
      const Rgb c = accuracy::series_colour(p.series);
      const int y = sy(p.issue);
      if (y >= top) imageio::draw_line(img, left, y, left + pw, y, c, 1);
    }
  }
  for (const Pt& p : pts)
    fill_rect(img, sx(p.x) - 3, sy(p.y) - 3, 7, 7, accuracy::series_colour(p.series));
  label(img, 12, 12,
        "Roofline: samples/s against voxel-port bytes per sample, " + t.at(0, "phantom") + " " +
            t.at(0, "size") + "x" + t.at(0, "size"),
        black, 2);
  label(img, 12, 34, "roofs: voxel port peak (grey diagonals), issue rate (lines by pipelines)",
        dark, 2);
  label(img, left + pw / 2 - text_width("voxel bytes per sample", 2) / 2, top + ph + 34,
        "voxel bytes per sample", dark, 2);
  const int lx = left + pw + 20;
  label(img, lx, top, "samples/s (log)", black, 2);
  for (size_t s = 0; s < pipes.size(); ++s) {
    const int y = top + 30 + int(s) * 24;
    fill_rect(img, lx, y + 2, 9, 9, accuracy::series_colour(int(s)));
    label(img, lx + 16, y, pipes[s] + " pipelines", black, 2);
  }
  return img;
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
