#include "leapcast/hwsweep/hwsweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include "leapcast/cost/cost.hpp"
#include "leapcast/hw/config.hpp"
#include "leapcast/params.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::hwsweep {

namespace fs = std::filesystem;

namespace {

// The pipeline stages in dataflow order (docs/architecture.md); a stage the model adds later
// still gets a column, after these.
const std::vector<std::string> kStages = {
    "ray_setup", "position", "skip",      "skip_decide", "ds_mem", "address",   "vox_mem", "interp",
    "classify",  "gradient", "shade_cos", "spec_lut",    "shade",  "composite", "pixel"};

bool is_switch(const std::string& axis) {
  return axis == "skip_unit" || axis == "cell_reuse" || axis == "gradient_block" ||
         axis == "ray_wave_sync" || axis == "cache_prefetch";
}

// Integer axes for which 0 is a value of its own: the plain pixel order (ray_tile), square tiles
// (ray_tile_rows), linear brick addresses (dram_brick_order), no prefetch distance and no miss
// slots (cache_miss_slots).
bool zero_allowed(const std::string& axis) {
  return axis == "ray_tile" || axis == "ray_tile_rows" || axis == "dram_brick_order" ||
         axis == "cache_prefetch_bricks" || axis == "ray_end_early" || axis == "cache_miss_slots";
}

// The shared memory ports: one per memory, serving every pipeline.
bool is_shared_port(const std::string& stage) {
  return stage == "vox_mem" || stage == "ds_mem";
}

bool is_positive_int(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return std::stoi(s) > 0;
}

// The canonical form of one axis value, or an InputError naming `where`.
std::string check_value(const std::string& axis, const std::string& raw, const std::string& where) {
  if (is_switch(axis)) {
    // The backends' rule (params.hpp), so a grid takes what --param takes; the point's command
    // line and CSV carry the canonical on/off.
    const std::optional<bool> on = parse_switch(raw);
    if (!on) {
      throw InputError(where + ": " + axis + " must be " + kSwitchSpellings + ", got '" + raw +
                       "'");
    }
    return *on ? "on" : "off";
  }
  if (axis == "memory") {
    if (raw != "banks" && raw != "cache") {
      throw InputError(where + ": memory must be banks or cache, got '" + raw + "'");
    }
    return raw;
  }
  if (zero_allowed(axis) && raw == "0") return raw;
  if (!is_positive_int(raw)) {
    throw InputError(where + ": " + axis + " needs a positive integer, got '" + raw + "'");
  }
  const std::string v = std::to_string(std::stoi(raw));
  if (axis == "banks" && v != "1" && v != "2" && v != "4" && v != "8") {
    throw InputError(where + ": banks must be 1, 2, 4 or 8, got '" + raw + "'");
  }
  if (axis == "cache_miss_slots" && std::stoi(v) > 64) {
    throw InputError(where + ": cache_miss_slots must be in [0, 64], got '" + raw + "'");
  }
  if (axis == "ray_end_early" && v != "1") {
    throw InputError(where + ": ray_end_early must be 0 or 1, got '" + raw + "'");
  }
  if (axis == "dram_brick_order" && v != "1") {
    throw InputError(where + ": dram_brick_order must be 0 (linear) or 1 (Morton), got '" + raw +
                     "'");
  }
  return v;
}

std::string known_axes() {
  std::string s;
  for (const std::string& n : axis_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

size_t axis_index(const std::string& name, const std::string& where) {
  const auto& names = axis_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw InputError(where + ": unknown axis '" + name + "' (valid: " + known_axes() + ")");
  }
  return size_t(it - names.begin());
}

// mem_latency sets both memory latencies, so it cannot be combined with either.
template <class Has>
void check_latency_axes(Has has, const std::string& where) {
  for (const char* one : {"voxel_mem_latency", "ds_mem_latency"}) {
    if (has("mem_latency") && has(one)) {
      throw InputError(where + ": mem_latency sets " + one + " too; give one of them");
    }
  }
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double counter(const FrameStats& f, const std::string& name) {
  const auto it = f.counters.find(name);
  return it == f.counters.end() ? 0.0 : it->second;
}

// Why the frame takes its cycles, from the busiest resource's utilisation `util`: a shared memory
// port near saturation ("memory port"), a pipeline unit issuing almost every cycle ("issue", the
// pipelines' issue rate), or nothing near saturation, so the rays in flight are waiting out unit
// and memory latencies ("latency").
std::string stall_reason(const std::string& busiest, double util) {
  constexpr double kSaturated = 0.85;
  if (util < kSaturated) return "latency";
  return (is_shared_port(busiest) ? "memory port " : "issue ") + busiest;
}

}  // namespace

const std::vector<std::string>& axis_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"pipelines",
                                  "rays_in_flight",
                                  "mem_latency",
                                  "skip_unit",
                                  "banks",
                                  "mem_ports",
                                  "clock_mhz",
                                  "voxel_mem_latency",
                                  "ds_mem_latency",
                                  "lut_latency",
                                  "cell_reuse",
                                  "gradient_block",
                                  "memory",
                                  "ray_tile",
                                  "ray_tile_rows",
                                  "ray_wave_sync",
                                  "cache_bricks",
                                  "cache_ways",
                                  "cache_prefetch",
                                  "cache_prefetch_bricks",
                                  "dram_brick_order",
                                  "ray_end_early",
                                  "cache_miss_slots"};
    for (const hw::NamedValue& l : hw::kLatencies) n.emplace_back(l.name);
    return n;
  }();
  return names;
}

Grid parse_grid(const std::vector<std::string>& specs) {
  if (specs.empty()) throw InputError("--grid: give at least one axis, e.g. pipelines=1,2,4,8");
  std::vector<Axis> by_index(axis_names().size());
  for (const std::string& spec : specs) {
    const std::string where = "--grid '" + spec + "'";
    const size_t eq = spec.find('=');
    if (eq == std::string::npos) throw InputError(where + ": expected NAME=V1,V2,...");
    const std::string name = spec.substr(0, eq);
    Axis& a = by_index[axis_index(name, where)];
    if (!a.name.empty()) throw InputError(where + ": axis " + name + " given twice");
    a.name = name;
    std::set<std::string> seen;
    for (const std::string& raw : split(spec.substr(eq + 1), ',')) {
      if (raw.empty()) throw InputError(where + ": empty value");
      const std::string v = check_value(name, raw, where);
      if (!seen.insert(v).second) throw InputError(where + ": value " + v + " given twice");
      a.values.push_back(v);
    }
  }
  check_latency_axes(
      [&](const std::string& n) { return !by_index[axis_index(n, "")].name.empty(); }, "--grid");
  Grid g;
  size_t total = 1;
  for (Axis& a : by_index) {
    if (a.name.empty()) continue;
    total *= a.values.size();
    if (total > 100000) throw InputError("--grid: more than 100000 points");
    g.push_back(std::move(a));
  }
  return g;
}

std::vector<Point> expand(const Grid& grid) {
  std::vector<Point> points(1);
  for (const Axis& a : grid) {
    std::vector<Point> next;
    next.reserve(points.size() * a.values.size());
    for (const Point& p : points) {
      for (const std::string& v : a.values) {
        Point q = p;
        q[a.name] = v;
        next.push_back(std::move(q));
      }
    }
    points = std::move(next);
  }
  return points;
}

Point parse_point(const std::vector<std::string>& assignments) {
  Point p;
  for (const std::string& kv : assignments) {
    const std::string where = "point '" + kv + "'";
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw InputError(where + ": expected NAME=VALUE");
    const std::string name = kv.substr(0, eq);
    axis_index(name, where);
    if (p.count(name)) throw InputError(where + ": " + name + " given twice");
    p[name] = check_value(name, kv.substr(eq + 1), where);
  }
  check_latency_axes([&](const std::string& n) { return p.count(n) > 0; }, "point");
  return p;
}

std::map<std::string, std::string> backend_params(const Point& point) {
  std::map<std::string, std::string> params;
  for (const auto& [name, value] : point) {
    if (name == "mem_latency") {
      params["voxel_mem_latency"] = value;
      params["ds_mem_latency"] = value;
    } else {
      params[name] = value;
    }
  }
  return params;
}

std::string shell_quote(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           std::string("_./=,:+-@%").find(c) != std::string::npos;
  });
  if (plain) return text;
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string result_path(const std::string& results_dir, int id) {
  char name[32];
  std::snprintf(name, sizeof name, "point-%05d.csv", id);
  return (fs::path(results_dir) / name).string();
}

std::vector<std::string> plan_lines(const Grid& grid, const PlanSettings& s) {
  std::vector<std::string> lines;
  int id = 0;
  for (const Point& p : expand(grid)) {
    ++id;
    std::string line = shell_quote(s.program) + " hwsweep point";
    // Appended piece by piece: GCC 12 flags `" " + temporary` with a false -Wrestrict.
    for (const std::string& a : s.common_args) line.append(" ").append(shell_quote(a));
    line.append(" --id ").append(std::to_string(id));
    for (const auto& [name, value] : p) line.append(" ").append(name).append("=").append(value);
    line.append(" -o ").append(shell_quote(result_path(s.results_dir, id)));
    lines.push_back(std::move(line));
  }
  return lines;
}

int Table::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : int(it - header.begin());
}

const std::string& Table::at(size_t row, const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw InputError("sweep table: no column '" + name + "'");
  return rows.at(row).at(size_t(c));
}

double Table::number(size_t row, const std::string& name) const {
  const std::string& s = at(row, name);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) {
    throw InputError("sweep table: row " + std::to_string(row + 1) + ", column " + name + ": '" +
                     s + "' is not a number");
  }
  return v;
}

namespace {

using AddColumn = std::function<void(const std::string& name, const std::string& value)>;

// The configuration columns: an axis the point gives holds its value, one it leaves out the
// value the backend used.
void add_knob_columns(const AddColumn& add, const PointInfo& info, const FrameStats& f0) {
  const auto axis = [&](const std::string& name, const std::string& effective) {
    const auto it = info.point.find(name);
    return it != info.point.end() ? it->second : effective;
  };
  const auto on_off = [&](const std::string& name) {
    return axis(name, counter(f0, name) > 0 ? "on" : "off");
  };
  const auto knob = [&](const std::string& name) {
    return axis(name, fixed(counter(f0, name), 0));
  };

  const double vox_lat = counter(f0, "voxel_mem_latency"), ds_lat = counter(f0, "ds_mem_latency");
  const double pipes = counter(f0, "pipelines"), r = counter(f0, "rays_in_flight");
  const double clock = counter(f0, "clock_mhz");
  add("pipelines", axis("pipelines", fixed(pipes, 0)));
  add("rays_in_flight", axis("rays_in_flight", fixed(r, 0)));
  add("mem_latency",
      axis("mem_latency",
           vox_lat == ds_lat ? fixed(vox_lat, 0) : fixed(vox_lat, 0) + "/" + fixed(ds_lat, 0)));
  add("skip_unit", on_off("skip_unit"));
  add("banks", knob("banks"));
  add("mem_ports", knob("mem_ports"));
  add("clock_mhz", axis("clock_mhz", fixed(clock, 0)));
  add("voxel_mem_latency", knob("voxel_mem_latency"));
  add("ds_mem_latency", knob("ds_mem_latency"));
  add("lut_latency", knob("lut_latency"));
  add("cell_reuse", on_off("cell_reuse"));
  add("gradient_block", on_off("gradient_block"));
  add("memory", axis("memory", counter(f0, "memory.cache") > 0 ? "cache" : "banks"));
  add("ray_tile", knob("ray_tile"));
  // The frame's counters do not echo these knobs, so a column not swept holds the default.
  add("ray_tile_rows", axis("ray_tile_rows", std::to_string(hw::kRayTileRows)));
  add("ray_wave_sync", axis("ray_wave_sync", hw::kRayWaveSync ? "on" : "off"));
  add("cache_bricks", knob("cache_bricks"));
  add("cache_ways", axis("cache_ways", std::to_string(hw::kCacheWays)));
  add("cache_prefetch", axis("cache_prefetch", "on"));
  add("cache_prefetch_bricks",
      axis("cache_prefetch_bricks", std::to_string(hw::kCachePrefetchBricks)));
  add("dram_brick_order", axis("dram_brick_order", std::to_string(hw::kDramBrickOrder)));
  add("ray_end_early", axis("ray_end_early", std::to_string(hw::kRayEndEarly)));
  add("cache_miss_slots", knob("cache_miss_slots"));
  for (const hw::NamedValue& l : hw::kLatencies) {
    add(l.name, axis(l.name, fixed(counter(f0, std::string("lat.") + l.name), 0)));
  }
}

}  // namespace

Table summarise(const PointInfo& info, const std::vector<FrameStats>& frames) {
  if (frames.empty()) throw InputError("hwsweep point: no frames rendered");
  double cycles = 0, busy_cycles = 0, conflicts = 0, slot_idle = 0, wall = 0, energy = 0;
  double vox_words = 0, ds_words = 0, bytes = 0, vox_bytes = 0;
  uint64_t rays = 0, iterations = 0, samples = 0, leaps = 0;
  std::vector<std::string> stages = kStages;
  for (const FrameStats& f : frames) {
    if (counter(f, "cycles") <= 0 || counter(f, "pipelines") <= 0) {
      throw InputError("hwsweep point: backend '" + f.backend +
                       "' reports no cycle counters (use systemc or rtl)");
    }
    for (const auto& [name, v] : f.counters) {
      if (name.rfind("unit.", 0) != 0 || name.size() < 10 ||
          name.compare(name.size() - 5, 5, ".busy") != 0)
        continue;
      const std::string st = name.substr(5, name.size() - 10);
      if (std::find(stages.begin(), stages.end(), st) == stages.end()) stages.push_back(st);
    }
  }
  const FrameStats& f0 = frames[0];
  const double pipes = counter(f0, "pipelines");
  const double r = counter(f0, "rays_in_flight");
  const double clock = counter(f0, "clock_mhz");
  const double read_slots = counter(f0, "banks") * counter(f0, "mem_ports");
  // With memory=cache the voxel stage is served by the brick cache, not by the bank ports, so
  // its utilisation is its own busy share like any unit's.
  const bool cache = counter(f0, "memory.cache") > 0;
  std::map<std::string, double> busy, ops;
  for (const FrameStats& f : frames) {
    const double c = counter(f, "cycles");
    cycles += c;
    busy_cycles += c * pipes;
    conflicts += counter(f, "mem.bank_conflict_cycles");
    slot_idle += counter(f, "sched.ray_slot_idle");
    wall += counter(f, "sim.wall_s");
    energy += counter(f, "energy.total_uj");
    vox_words += counter(f, "mem.voxel_reads") + counter(f, "mem.gradient_reads");
    ds_words += counter(f, "mem.distance_reads");
    bytes += counter(f, "bytes.total");
    vox_bytes += counter(f, "bytes.voxel");
    rays += f.rays;
    iterations += f.iterations;
    samples += f.samples;
    leaps += f.leaps;
    for (const std::string& st : stages) {
      busy[st] += counter(f, "unit." + st + ".busy");
      ops[st] += counter(f, "unit." + st + ".ops");
    }
  }
  const double n = double(frames.size());
  const double per_frame = cycles / n;
  const double fps = clock * 1e6 / per_frame;
  const auto per_ray = [&](uint64_t v) { return rays ? fixed(double(v) / double(rays), 3) : "0"; };
  // A pipeline's own unit: the share of its cycles in which it issued. A shared memory port
  // (every pipeline's requests meet there, several in one cycle on different banks): the share
  // of its read slots (banks x ports per cycle) that served a word, so 1.0 is the port saturated.
  std::map<std::string, double> util;
  for (const std::string& st : stages) {
    if (st == "vox_mem" && read_slots > 0 && !cache) {
      util[st] = vox_words / (cycles * read_slots);
    } else if (st == "ds_mem" && read_slots > 0) {
      util[st] = ds_words / (cycles * read_slots);
    } else {
      util[st] = busy[st] / busy_cycles;
    }
  }
  Table t;
  std::vector<std::string> row;
  const auto add = [&](const std::string& name, const std::string& value) {
    t.header.push_back(name);
    row.push_back(value);
  };
  std::string views;
  for (const std::string& v : info.views) views += (views.empty() ? "" : "+") + v;
  add("id", std::to_string(info.id));
  add("phantom", info.phantom);
  add("size", std::to_string(info.size));
  add("views", views);
  add_knob_columns(add, info, f0);
  add("method", f0.method);
  add("leap_status", f0.leap_status);
  add("frames", std::to_string(frames.size()));
  add("cycles_per_frame", fixed(per_frame, 1));
  add("fps_modelled", fixed(fps, 3));
  add("frame_ms", fixed(per_frame / (clock * 1e3), 4));
  add("iterations_per_ray", per_ray(iterations));
  add("samples_per_ray", per_ray(samples));
  add("leaps_per_ray", per_ray(leaps));
  add("bank_wait_frac", fixed(conflicts / busy_cycles, 4));
  add("slot_idle_frac", fixed(r > 0 ? slot_idle / (busy_cycles * r) : 0.0, 4));

  // The bottleneck over units and shared ports alike, and why the frame takes its cycles.
  std::string busiest;
  double top = -1;
  for (const std::string& st : stages) {
    if (util[st] > top) top = util[st], busiest = st;
  }
  add("busiest_unit", busiest);
  add("stall_reason", stall_reason(busiest, top));

  // Cost (model/cost): energy from the counters, memories sized for this volume and image,
  // logic from the synthesis results when there are any.
  const double energy_uj = energy / n;
  cost::MemoryConfig mc;
  for (int k = 0; k < 3; ++k) mc.dims[k] = info.dims[k];
  const auto skip = info.point.find("skip_unit");
  mc.distance = skip != info.point.end() ? skip->second == "on" : counter(f0, "skip_unit") > 0;
  mc.pipelines = int(pipes);
  mc.rays_in_flight = int(r);
  mc.image_w = mc.image_h = info.size;
  if (cache) {
    const double edge = double(1 << int(counter(f0, "cache_brick_log2")));
    mc.cache_bytes = counter(f0, "cache_bricks") * edge * edge * edge * 2.0;  // 16-bit words
    mc.cache_miss_slots = int(counter(f0, "cache_miss_slots"));
  }
  const cost::MemoryArea mem = cost::memory_area(mc);
  add("memory_mm2", fixed(mem.on_chip_mm2, 4));
  add("offchip_mb", fixed(mem.off_chip_mb, 2));
  for (const char* c : {"logic_mm2", "area_mm2", "fmax_mhz", "clock_reachable", "fps_per_mm2"})
    add(c, "unknown");
  add("energy_per_frame_uj", fixed(energy_uj, 3));
  // Its breakdown by action (energy.<action>_uj of the frames' stats, mean per frame).
  for (const auto& [name, v] : f0.counters) {
    if (name.rfind("energy.", 0) != 0 || name == "energy.total_uj" || name == "energy.dma_uj")
      continue;
    double sum = 0;
    for (const FrameStats& f : frames) sum += counter(f, name);
    add(name, fixed(sum / n, 3));
  }
  add("frames_per_joule", energy_uj > 0 ? fixed(1e6 / energy_uj, 1) : "0");
  add("bytes_per_sample", samples ? fixed(bytes / double(samples), 3) : "0");
  add("vox_bytes_per_sample", samples ? fixed(vox_bytes / double(samples), 3) : "0");
  add("samples_per_s", fixed(double(samples) / n * fps, 0));
  add("bw_total_gbs", fixed(bytes / n * fps * 1e-9, 3));
  add("bw_voxel_gbs", fixed(vox_bytes / n * fps * 1e-9, 3));
  // The roofs of this point: the voxel port's peak (read slots x 2 bytes per cycle) and the
  // pipelines' issue rate (one operation per unit per cycle, over the busiest unit's operations
  // per sample).
  double most_ops = 0;
  for (const std::string& st : stages)
    if (!is_shared_port(st)) most_ops = std::max(most_ops, ops[st]);
  add("vox_port_peak_gbs", fixed(read_slots * 2.0 * clock * 1e6 * 1e-9, 3));
  add("issue_roof_samples_per_s",
      most_ops > 0 ? fixed(pipes * clock * 1e6 * double(samples) / most_ops, 0) : "0");
  for (const std::string& st : stages) add("util." + st, fixed(util[st], 4));
  add("sim_wall_s", fixed(wall, 3));
  t.rows.push_back(std::move(row));
  if (info.synth) price_logic(t, *info.synth);
  return t;
}

void price_logic(Table& t, const cost::SynthResults& synth) {
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double logic =
        synth.logic_mm2(int(t.number(i, "pipelines")), t.at(i, "skip_unit") == "on");
    const double area = logic + t.number(i, "memory_mm2");
    const auto set = [&](const std::string& col, const std::string& v) {
      t.rows[i][size_t(t.column(col))] = v;
    };
    t.at(i, "area_mm2");  // the columns exist (InputError naming the first one if not)
    set("logic_mm2", fixed(logic, 4));
    set("area_mm2", fixed(area, 4));
    set("fmax_mhz", fixed(synth.fmax_mhz, 1));
    set("clock_reachable", t.number(i, "clock_mhz") <= synth.fmax_mhz ? "yes" : "no");
    set("fps_per_mm2", fixed(t.number(i, "fps_modelled") / area, 3));
  }
}

std::string to_csv(const Table& t) {
  std::string out;
  const auto line = [&](const std::vector<std::string>& fields) {
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    out += "\n";
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  return out;
}

Table parse_csv(const std::string& text, const std::string& what) {
  Table t;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line.find('"') != std::string::npos) {
      throw InputError(what + ":" + std::to_string(n) + ": quoted fields are not supported");
    }
    std::vector<std::string> fields = split(line, ',');
    if (t.header.empty()) {
      t.header = std::move(fields);
      std::set<std::string> seen;
      for (const std::string& h : t.header) {
        if (h.empty() || !seen.insert(h).second) {
          throw InputError(what + ":1: empty or repeated column name '" + h + "'");
        }
      }
      continue;
    }
    if (fields.size() != t.header.size()) {
      throw InputError(what + ":" + std::to_string(n) + ": " + std::to_string(fields.size()) +
                       " fields, the header has " + std::to_string(t.header.size()));
    }
    t.rows.push_back(std::move(fields));
  }
  if (t.header.empty()) throw InputError(what + ": empty file");
  return t;
}

Table merge_dir(const std::string& dir, int expect) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("point-", 0) == 0 && name.size() > 10 &&
        name.compare(name.size() - 4, 4, ".csv") == 0) {
      files.push_back(e.path());
    }
  }
  if (ec) throw InputError(dir + ": cannot list: " + ec.message());
  if (files.empty()) throw InputError(dir + ": no point-*.csv files");
  std::sort(files.begin(), files.end());

  Table merged;
  std::map<long, std::vector<std::string>> by_id;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    if (!in) throw InputError(f.string() + ": cannot read");
    const Table t = parse_csv(ss.str(), f.string());
    if (merged.header.empty()) {
      merged.header = t.header;
      for (const char* c :
           {"id", "pipelines", "rays_in_flight", "cycles_per_frame", "fps_modelled"}) {
        if (merged.column(c) < 0) throw InputError(f.string() + ": no column '" + c + "'");
      }
    } else if (t.header != merged.header) {
      throw InputError(f.string() + ": header differs from " + files[0].string() +
                       " (points from different sweeps or versions)");
    }
    if (t.rows.empty()) throw InputError(f.string() + ": no result row");
    for (size_t i = 0; i < t.rows.size(); ++i) {
      const std::string where = f.string() + ":" + std::to_string(i + 2);
      const std::string& id = t.rows[i][size_t(t.column("id"))];
      if (!is_positive_int(id)) throw InputError(where + ": id '" + id + "' is not a point id");
      for (const char* c : {"cycles_per_frame", "fps_modelled"}) {
        const std::string& s = t.rows[i][size_t(t.column(c))];
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v <= 0) {
          throw InputError(where + ": " + c + " '" + s + "' is not a positive number");
        }
      }
      if (!by_id.emplace(std::stol(id), t.rows[i]).second) {
        throw InputError(where + ": point " + id + " appears twice");
      }
    }
  }
  if (expect > 0) {
    std::string missing;
    int count = 0;
    for (int id = 1; id <= expect; ++id) {
      if (by_id.count(id)) continue;
      if (++count > 10) continue;
      // Appended piece by piece: GCC 12 flags `"," + temporary` with a false -Wrestrict.
      if (!missing.empty()) missing.push_back(',');
      missing.append(std::to_string(id));
    }
    if (count > 0) {
      throw InputError(dir + ": " + std::to_string(count) + " of " + std::to_string(expect) +
                       " points missing (" + missing + (count > 10 ? ",..." : "") + ")");
    }
    if (long(by_id.size()) > expect || by_id.rbegin()->first > expect) {
      throw InputError(dir + ": point " + std::to_string(by_id.rbegin()->first) +
                       " is beyond the " + std::to_string(expect) + " expected");
    }
  }
  for (auto& [id, row] : by_id) merged.rows.push_back(std::move(row));
  return merged;
}

std::string to_markdown(const Table& t) {
  std::string md =
      "| id | pipelines | rays in flight | mem latency | skip unit | banks | ports | memory "
      "| cycles/frame | modelled fps | busiest unit (util) | stall reason | energy/frame (uJ) "
      "| bytes/sample | area (mm^2) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto text = [&](size_t i, const char* col) {
    return t.column(col) >= 0 ? t.at(i, col) : std::string("-");
  };
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string busiest = t.at(i, "busiest_unit");
    const std::string area = text(i, "area_mm2");
    md += "| " + t.at(i, "id") + " | " + t.at(i, "pipelines") + " | " + t.at(i, "rays_in_flight") +
          " | " + t.at(i, "mem_latency") + " | " + t.at(i, "skip_unit") + " | " + t.at(i, "banks") +
          " | " + t.at(i, "mem_ports") + " | " + text(i, "memory") + " | " +
          fixed(t.number(i, "cycles_per_frame"), 0) + " | " +
          fixed(t.number(i, "fps_modelled"), 1) + " | " + busiest + " (" +
          fixed(100 * t.number(i, "util." + busiest), 0) + " %) | " + text(i, "stall_reason") +
          " | " + text(i, "energy_per_frame_uj") + " | " + text(i, "bytes_per_sample") + " | " +
          (area == "unknown" || area == "-" ? area : fixed(t.number(i, "area_mm2"), 2)) + " |\n";
  }
  return md;
}

}  // namespace leapcast::hwsweep
