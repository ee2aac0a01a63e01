#include "leapcast/io/memory_budget.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "io_util.hpp"

namespace leapcast::io {

namespace {

constexpr uint64_t kUnlimited = std::numeric_limits<uint64_t>::max();

void take(std::optional<MemoryLimit>& best, uint64_t bytes, const char* source) {
  if (!best || bytes < best->bytes) best = MemoryLimit{bytes, source};
}

std::optional<uint64_t> read_number(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text == "max") return std::nullopt;
  const auto v = detail::parse_int(text);
  if (!v || *v < 0) return std::nullopt;
  return static_cast<uint64_t>(*v);
}

uint64_t headroom(uint64_t limit, uint64_t used) {
  return used >= limit ? 0 : limit - used;
}

// The process's cgroup path in the v2 hierarchy ("0::/path") or the v1 memory controller.
std::string cgroup_path(bool v2) {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    const size_t a = line.find(':');
    const size_t b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string id = line.substr(0, a), controllers = line.substr(a + 1, b - a - 1);
    if (v2 ? (id == "0" && controllers.empty()) : controllers == "memory")
      return line.substr(b + 1);
  }
  return "";
}

void cgroup_limits(std::optional<MemoryLimit>& best) {
  // v2: this cgroup and every ancestor may cap us.
  for (bool v2 : {true, false}) {
    const std::string root = v2 ? "/sys/fs/cgroup" : "/sys/fs/cgroup/memory";
    const char* max_file = v2 ? "/memory.max" : "/memory.limit_in_bytes";
    const char* cur_file = v2 ? "/memory.current" : "/memory.usage_in_bytes";
    std::string rel = cgroup_path(v2);
    for (;;) {
      const std::string dir = root + (rel == "/" ? "" : rel);
      const auto max = read_number(dir + max_file);
      // v1 reports "no limit" as a huge page-rounded number.
      if (max && *max < (uint64_t{1} << 60)) {
        const auto cur = read_number(dir + cur_file);
        take(best, headroom(*max, cur.value_or(0)),
             v2 ? "cgroup memory.max" : "cgroup memory.limit_in_bytes");
      }
      if (rel.empty() || rel == "/") break;
      const size_t slash = rel.find_last_of('/');
      rel = slash == 0 || slash == std::string::npos ? "/" : rel.substr(0, slash);
    }
  }
}

void meminfo(std::optional<MemoryLimit>& best) {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") {
      take(best, kb * 1024, "MemAvailable");
      return;
    }
  }
}

void rlimits(std::optional<MemoryLimit>& best) {
  // /proc/self/statm: size resident shared text lib data dt, in pages.
  uint64_t size = 0, resident = 0, shared = 0, text = 0, lib = 0, data = 0;
  {
    std::ifstream in("/proc/self/statm");
    in >> size >> resident >> shared >> text >> lib >> data;
  }
  const uint64_t page = static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
  struct rlimit r {};
  if (::getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    take(best, headroom(r.rlim_cur, size * page), "RLIMIT_AS");
  if (::getrlimit(RLIMIT_DATA, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    take(best, headroom(r.rlim_cur, data * page), "RLIMIT_DATA");
}

std::optional<uint64_t> parse_size(std::string text) {
  uint64_t scale = 1;
  for (const char* suffix : {"iB", "B"}) {
    const std::string s = suffix;
    if (text.size() > s.size() && text.compare(text.size() - s.size(), s.size(), s) == 0) {
      text.resize(text.size() - s.size());
      break;
    }
  }
  if (!text.empty()) {
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(text.back())));
    const std::string units = "KMGT";
    const size_t k = units.find(u);
    if (k != std::string::npos) {
      scale = uint64_t{1} << (10 * (k + 1));
      text.pop_back();
    }
  }
  const auto v = detail::parse_double(text);
  if (!v || *v < 0.0 || *v * static_cast<double>(scale) >= 1.8e19) return std::nullopt;
  return static_cast<uint64_t>(*v * static_cast<double>(scale));
}

}  // namespace

std::optional<MemoryLimit> usable_memory() {
  std::optional<MemoryLimit> best;
  const char* env = std::getenv("LEAPCAST_MEMORY_LIMIT");
  const std::string mode = env == nullptr ? "auto" : detail::lower(detail::trim(env));
  if (mode == "off") return std::nullopt;
  if (mode != "auto" && !mode.empty()) {
    const auto cap = parse_size(std::string(detail::trim(env)));
    if (!cap) {
      throw InputError(std::string("LEAPCAST_MEMORY_LIMIT: expected a size (e.g. 8G), auto or "
                                   "off, got '") +
                       detail::one_line(env) + "'");
    }
    take(best, *cap, "LEAPCAST_MEMORY_LIMIT");
  }
  cgroup_limits(best);
  meminfo(best);
  rlimits(best);
  return best;
}

void check_memory(uint64_t bytes, const std::string& what) {
  const auto limit = usable_memory();
  if (!limit || bytes <= limit->bytes) return;
  throw InputError(what + " needs " + format_bytes(bytes) + ", this process can use " +
                   format_bytes(limit->bytes) + " (" + limit->source +
                   "; LEAPCAST_MEMORY_LIMIT=off skips this check)");
}

uint64_t grid_bytes(glm::ivec3 dims, double bytes_per_voxel) {
  const double v = std::max(0.0, static_cast<double>(dims.x)) *
                   std::max(0.0, static_cast<double>(dims.y)) *
                   std::max(0.0, static_cast<double>(dims.z)) * bytes_per_voxel;
  return v >= 1.8e19 ? kUnlimited : static_cast<uint64_t>(std::ceil(v));
}

std::string format_bytes(uint64_t bytes) {
  if (bytes == kUnlimited) return "more than 16 EiB";
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  double v = static_cast<double>(bytes);
  int u = -1;
  while (v >= 1024.0 && u < 5) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
  return buf;
}

}  // namespace leapcast::io
