#include "zbuffer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

namespace leapcast::software {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// True when the eye's cell and its 26 neighbours have every corner at or below the threshold: no
// triangle lies within a cell of the eye, so it is outside the closed mesh, only front faces can
// be nearest, and none is so near that the rasteriser's near clip could drop it.
bool eye_outside(const Volume& v, const glm::dvec3& eye, int transparent_max) {
  const glm::dvec3 q = v.index_of_world(eye);
  for (int a = 0; a < 3; ++a) {
    if (!(q[a] > -2.0 && q[a] < double(v.dims[a]) + 1.0)) return true;  // a cell beyond the box
  }
  const int bx = int(std::floor(q.x)), by = int(std::floor(q.y)), bz = int(std::floor(q.z));
  for (int z = bz - 1; z <= bz + 2; ++z) {
    for (int y = by - 1; y <= by + 2; ++y) {
      for (int x = bx - 1; x <= bx + 2; ++x) {
        if (v.contains(x, y, z) && int(voxel12(v.at(x, y, z))) > transparent_max) return false;
      }
    }
  }
  return true;
}

}  // namespace

std::vector<ParamSpec> ZbufferOptions::params() {
  return {
      number_param("zbuffer_margin", -1.0, -std::numeric_limits<double>::infinity(), 100.0,
                   "method zbuffer: mm a ray starts before the rasterised depth (negative: one "
                   "cell diagonal)"),
      int_param("zbuffer_dilate", 2, 0, 4,
                "method zbuffer: the depth is the nearest within this many pixels"),
      switch_param("zbuffer_exact", false,
                   "method zbuffer: the paper's start at the depth itself, no margin or dilation"),
  };
}

ZbufferOptions ZbufferOptions::from_params(const ParamDict& params) {
  ZbufferOptions o;
  o.margin_mm = params.get_number("zbuffer_margin");
  o.dilate = params.get_int("zbuffer_dilate");
  o.exact_depth = params.get_switch("zbuffer_exact");
  return o;
}

std::vector<int> Zbuffer::start_indices(const std::shared_ptr<const Volume>& volume,
                                        int transparent_max, const Camera& camera, int width,
                                        int height, double step_mm, const ZbufferOptions& options,
                                        const int* previous, ZbufferTimes* times) {
  const size_t npix = size_t(width) * size_t(height);
  ZbufferTimes t;
  // With nothing transparent there is no surface to start at: every ray starts at its first
  // sample, as pure does.
  if (transparent_max < 0) {
    std::vector<int> starts(npix, 0);
    if (previous) std::copy(previous, previous + npix, starts.begin());
    if (times) *times = t;
    return starts;
  }
  if (!mesh_ || mesh_volume_ != volume || mesh_tmax_ != transparent_max) {
    const auto t0 = std::chrono::steady_clock::now();
    mesh_ = std::make_shared<const SurfaceMesh>(
        extract_surface(*volume, double(transparent_max) + 0.5));
    mesh_volume_ = volume;
    mesh_tmax_ = transparent_max;
    t.mesh_ms = ms_since(t0);
    t.mesh_built = true;
  }
  t.triangles = mesh_->triangles.size();
  t.vertices = mesh_->vertices.size();

  const auto t1 = std::chrono::steady_clock::now();
  depth_ = rasterise_depth(*mesh_, camera, width, height,
                           eye_outside(*volume, camera.position, transparent_max));
  const double margin =
      options.exact_depth
          ? 0.0
          : (options.margin_mm < 0.0 ? glm::length(volume->spacing_mm) : options.margin_mm);
  const int r = options.exact_depth ? 0 : options.dilate;
  std::vector<int> starts(npix);
  const DepthImage& d = depth_;
  tbb::parallel_for(0, height, [&](int y) {
    for (int x = 0; x < width; ++x) {
      float nearest = std::numeric_limits<float>::infinity();
      bool behind = false;
      for (int yy = std::max(0, y - r); yy <= std::min(height - 1, y + r); ++yy) {
        for (int xx = std::max(0, x - r); xx <= std::min(width - 1, x + r); ++xx) {
          const size_t i = d.index(xx, yy);
          if (d.triangle[i] < 0) continue;
          nearest = std::min(nearest, d.depth[i]);
          behind = behind || d.front[i] == 0;
        }
      }
      int s;
      if (behind) {
        s = 0;
      } else if (!std::isfinite(nearest)) {
        s = -1;
      } else if (options.exact_depth) {
        s = int(std::min(std::ceil(double(nearest) / step_mm), double(1 << 24)));
      } else {
        s = int(std::clamp(std::floor((double(nearest) - margin) / step_mm), 0.0, double(1 << 24)));
      }
      const size_t i = d.index(x, y);
      if (previous) {
        const int p = previous[i];
        s = (p < 0 || s < 0) ? -1 : std::max(p, s);
      }
      starts[i] = s;
    }
  });
  t.raster_ms = ms_since(t1);
  if (times) *times = t;
  return starts;
}

}  // namespace leapcast::software
