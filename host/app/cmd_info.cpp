#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "leapcast/io/volume_io.hpp"

namespace leapcast::app {

int run_info(const std::string& path, const std::string& rescale) {
  io::ReadOptions options;
  if (!rescale.empty()) options.rescale = io::parse_rescale(rescale, "--rescale");
  const Volume v = io::read_volume(path, options);
  int lo = 32767, hi = -32768;
  double sum = 0.0;
  for (int16_t h : v.hu) {
    lo = std::min<int>(lo, h);
    hi = std::max<int>(hi, h);
    sum += h;
  }
  std::printf("%s\n", path.c_str());
  std::printf("  dims      %d x %d x %d (%zu voxels, %.1f MiB)\n", v.dims.x, v.dims.y, v.dims.z,
              v.voxel_count(), double(v.voxel_count()) * 2.0 / (1024.0 * 1024.0));
  std::printf("  spacing   %.4f x %.4f x %.4f mm\n", v.spacing_mm.x, v.spacing_mm.y,
              v.spacing_mm.z);
  std::printf("  origin    %.3f, %.3f, %.3f mm\n", v.origin_mm.x, v.origin_mm.y, v.origin_mm.z);
  std::printf("  extent    %.1f x %.1f x %.1f mm\n", v.dims.x * v.spacing_mm.x,
              v.dims.y * v.spacing_mm.y, v.dims.z * v.spacing_mm.z);
  std::printf("  values    %d .. %d, mean %.1f\n", lo, hi, sum / double(v.voxel_count()));
  return 0;
}

int run_params(const std::string& backend) {
  const std::vector<std::string> names =
      backend.empty() ? renderer_names() : std::vector<std::string>{backend};
  // Backends that declare the same parameters (systemc and rtl) share one table.
  std::vector<std::pair<std::string, std::string>> tables;  // heading, table
  for (const std::string& n : names) {
    const std::string md = params_markdown(renderer_params(n));
    if (!tables.empty() && tables.back().second == md) {
      tables.back().first += ", " + n;
    } else {
      tables.emplace_back(n, md);
    }
  }
  for (size_t i = 0; i < tables.size(); ++i) {
    std::printf("%s## %s\n\n%s", i ? "\n" : "", tables[i].first.c_str(), tables[i].second.c_str());
  }
  return 0;
}

}  // namespace leapcast::app
