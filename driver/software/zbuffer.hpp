// The paper's comparator, Z-buffer-assisted ray casting: a Marching Cubes surface at the TF's
// transparency threshold, rasterised at the frame's view, gives each ray its first sample.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "leapcast/camera.hpp"
#include "leapcast/params.hpp"
#include "leapcast/surface.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::software {

struct ZbufferOptions {
  // Rays start this far (mm) before the rasterised depth, rounded down to whole steps. Negative:
  // one cell diagonal |h|, the reach of a cell whose corners are visible but whose triangles
  // the ray misses.
  double margin_mm = -1.0;
  // The depth of a pixel is the nearest over the (2r+1)^2 pixels around it, so rays that pass
  // just outside a silhouette still start before the wall they graze. With r = 1 one pixel of the
  // pipe's 512^2 view came out one level off pure; r = 2 matched on every view measured.
  int dilate = 2;
  // The paper's way: start at the first step at or beyond the depth itself, no margin, no
  // dilation (not lossless; a measure of what the margin buys).
  bool exact_depth = false;

  // The parameters "zbuffer_margin", "zbuffer_dilate" and "zbuffer_exact", which a backend
  // declares among its own, and the options read from them.
  static std::vector<ParamSpec> params();
  static ZbufferOptions from_params(const ParamDict& params);
};

struct ZbufferTimes {
  double mesh_ms = 0.0;    // Marching Cubes, on the frame that (re)built the surface
  double raster_ms = 0.0;  // depth rasterisation and start indices, every frame
  bool mesh_built = false;
  size_t triangles = 0;
  size_t vertices = 0;
};

class Zbuffer {
 public:
  // Per pixel, row-major: the first sample index of its ray (the software backend's
  // start_after convention): -1 when the ray meets no surface (nothing to sample), 0 when it
  // starts behind one (the eye is inside the region above the threshold), otherwise
  // floor((depth - margin) / step) clamped at 0. `transparent_max` is the highest 12-bit value
  // the TF keeps transparent; the surface is at transparent_max + 0.5. If `previous` is given
  // (another per-ray start, same convention), the later of the two wins.
  std::vector<int> start_indices(const std::shared_ptr<const Volume>& volume, int transparent_max,
                                 const Camera& camera, int width, int height, double step_mm,
                                 const ZbufferOptions& options, const int* previous,
                                 ZbufferTimes* times);

  // The surface last used (nullptr before the first frame).
  const SurfaceMesh* mesh() const { return mesh_.get(); }
  const DepthImage& depth() const { return depth_; }

 private:
  std::shared_ptr<const SurfaceMesh> mesh_;
  std::shared_ptr<const Volume> mesh_volume_;  // held, so that its address cannot be reused
  int mesh_tmax_ = -2;
  DepthImage depth_;
};

}  // namespace leapcast::software
