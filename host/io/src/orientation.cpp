#include "orientation.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include <glm/geometric.hpp>

#include "buffer.hpp"
#include "io_util.hpp"

namespace leapcast::io::detail {

namespace {

std::string describe(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
  return buf;
}

}  // namespace

AxisMap map_to_world_axes(const FileGrid& grid, const std::string& path) {
  for (int a = 0; a < 3; ++a) {
    if (grid.dims[a] <= 0) {
      fail(path, "axis " + std::to_string(a) + " has " + std::to_string(grid.dims[a]) +
                     " samples; every axis needs at least one");
    }
    if (!std::isfinite(grid.spacing[a]) || grid.spacing[a] <= 0.0) {
      fail(path, "voxel spacing along axis " + std::to_string(a) + " is " +
                     format_double(grid.spacing[a]) + "; it must be finite and positive");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(grid.origin[a])) fail(path, "the volume origin is not finite");
  }

  AxisMap map;
  std::array<int, 3> world_axis_of{-1, -1, -1};
  std::array<bool, 3> reversed{false, false, false};
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 d = grid.axis_dir[a];
    const double len = glm::length(d);
    if (!std::isfinite(len) || len < 1e-6) {
      fail(path, "the direction of axis " + std::to_string(a) + " is missing or zero");
    }
    const glm::dvec3 u = d / len;
    int best = 0;
    for (int w = 1; w < 3; ++w) {
      if (std::abs(u[w]) > std::abs(u[best])) best = w;
    }
    for (int w = 0; w < 3; ++w) {
      if (w != best && std::abs(u[w]) > kAxisTolerance) {
        fail(path, "axis " + std::to_string(a) + " runs along " + describe(u) +
                       ", which is oblique to the patient axes; only axis-aligned orientations "
                       "are supported (reslice the scan first)");
      }
    }
    for (int b = 0; b < a; ++b) {
      if (world_axis_of[b] == best) {
        fail(path, "axes " + std::to_string(b) + " and " + std::to_string(a) +
                       " both run along world axis " + std::to_string(best));
      }
    }
    world_axis_of[a] = best;
    reversed[a] = u[best] < 0.0;
  }

  for (int a = 0; a < 3; ++a) {
    const int w = world_axis_of[a];
    map.dims[w] = grid.dims[a];
    map.spacing[w] = grid.spacing[a];
  }
  const std::array<std::ptrdiff_t, 3> out_stride{
      1, map.dims.x, static_cast<std::ptrdiff_t>(map.dims.x) * map.dims.y};
  glm::dvec3 origin = grid.origin;
  map.base = 0;
  map.identity = true;
  for (int a = 0; a < 3; ++a) {
    const int w = world_axis_of[a];
    const std::ptrdiff_t s = out_stride[w];
    if (reversed[a]) {
      // File index 0 becomes the far end of the world axis; the Volume origin moves to what was
      // the file's last sample along this axis.
      map.stride[a] = -s;
      map.base += s * (grid.dims[a] - 1);
      origin += grid.axis_dir[a] / glm::length(grid.axis_dir[a]) * grid.spacing[a] *
                static_cast<double>(grid.dims[a] - 1);
    } else {
      map.stride[a] = s;
    }
    if (w != a || reversed[a]) map.identity = false;
  }
  map.origin = origin;
  return map;
}

Volume make_volume(const AxisMap& map) {
  Volume v;
  v.dims = map.dims;
  v.spacing_mm = map.spacing;
  v.origin_mm = map.origin;
  allocate_voxels(v.hu, v.voxel_count());
  return v;
}

}  // namespace leapcast::io::detail
