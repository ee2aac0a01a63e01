// A CPU depth rasteriser for the Z-buffer-assisted comparator: the nearest surface of a mesh along
// every pixel's ray, with the renderer's camera model (driver/include/leapcast/camera.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "leapcast/camera.hpp"
#include "leapcast/image.hpp"
#include "leapcast/lighting.hpp"
#include "marching_cubes.hpp"

namespace leapcast::software {

struct DepthImage {
  int width = 0, height = 0;
  // Distance in mm along the pixel's unit ray from the eye to the nearest triangle that the
  // pixel centre falls in (edges included), +inf where there is none.
  std::vector<float> depth;
  std::vector<int32_t> triangle;  // that triangle, -1 where there is none
  // 1 where the nearest triangle faces the eye (its normal points back along the ray): seen
  // from the low-value side. 0 means the eye looks at it from behind, from inside the region
  // above the iso value.
  std::vector<uint8_t> front;

  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

// Rasterises every triangle at the pixel centres. Triangles are clipped at 1 um in front of the
// eye; depth is the exact intersection of the pixel's ray with the triangle's plane. Parallel
// over triangles (oneTBB, caller's arena) with one buffer per thread, merged by nearest depth
// and then lowest triangle index, so the result does not depend on the thread count.
// cull_back skips triangles seen from behind. For a closed, oriented mesh and an eye outside it
// (on the low-value side) that changes nothing: the first surface a ray meets faces it.
DepthImage rasterise_depth(const Mesh& mesh, const Camera& camera, int width, int height,
                           bool cull_back = false);

// A surface-shaded picture of the mesh as the paper's Fig. 2a/3a: the headlight model of
// docs/rendering-model.md (c = |N.L| with L along the ray) on the colour `rgb`, with normals
// interpolated from area-weighted vertex normals. Background black, alpha 0.
Image shade_mesh(const Mesh& mesh, const DepthImage& depth, const Camera& camera,
                 const Lighting& lighting, const float rgb[3]);

}  // namespace leapcast::software
