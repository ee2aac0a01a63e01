// The isosurface of a volume and its depth image: the surface the paper's Z-buffer-assisted
// comparator rasterises to start its rays, for host programs that show or save it (leapcast mesh,
// leapcast bench). The software backend's zbuffer method uses these same functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/image.hpp"
#include "leapcast/lighting.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {

// An indexed triangle mesh in world mm. Every triangle is wound counter-clockwise when seen from
// the side whose values are below the iso value, so its right-hand normal points out of the
// region above it (into the lumen for a colon wall, outward for a solid ball).
struct SurfaceMesh {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;

  double area() const;
  // Volume enclosed by a closed mesh (positive when the normals point outward).
  double signed_volume() const;
};

// Marching Cubes: the surface s = iso of the trilinear field of the 12-bit voxel values
// (voxel12(hu)) over every cell of the renderer's support box, that is with the voxels just
// outside the volume reading 0 as the renderers read them. A corner is inside when its value is
// above iso.
//
// The case table is generated from one rule applied to each cube face: walking a face, every run
// of inside corners is cut off by one segment; a face with two diagonal inside corners therefore
// gets two segments, and since the rule reads only the face's own four corners, the two cells
// sharing a face cut it alike. For iso > 0 the mesh is closed: every edge is used by exactly two
// triangles, once in each direction. Vertices on a grid edge are shared by every cell around it.
// Parallel over z slabs (oneTBB, in the caller's arena); the output does not depend on the thread
// count.
SurfaceMesh extract_surface(const Volume& volume, double iso);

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

// Rasterises every triangle at the pixel centres, with the renderer's camera model
// (camera.hpp). Triangles are clipped at 1 um in front of the eye; depth is the exact
// intersection of the pixel's ray with the triangle's plane. Parallel over triangles (oneTBB,
// caller's arena) with one buffer per thread, merged by nearest depth and then lowest triangle
// index, so the result does not depend on the thread count. cull_back skips triangles seen from
// behind. For a closed, oriented mesh and an eye outside it (on the low-value side) that changes
// nothing: the first surface a ray meets faces it.
DepthImage rasterise_depth(const SurfaceMesh& mesh, const Camera& camera, int width, int height,
                           bool cull_back = false);

// A surface-shaded picture of the mesh as the paper's Fig. 2a/3a: the headlight model of
// docs/rendering-model.md (c = |N.L| with L along the ray) on the colour `rgb`, with normals
// interpolated from area-weighted vertex normals. Background black, alpha 0.
Image shade_surface(const SurfaceMesh& mesh, const DepthImage& depth, const Camera& camera,
                    const Lighting& lighting, const float rgb[3]);

}  // namespace leapcast
