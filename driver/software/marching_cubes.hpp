// Marching Cubes over a CT volume: the isosurface the paper's Z-buffer-assisted comparator
// rasterises to start its rays.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/volume.hpp"

namespace leapcast::software {

// An indexed triangle mesh in world mm. Every triangle is wound counter-clockwise when seen from
// the side whose values are below the iso value, so its right-hand normal points out of the
// region above it (into the lumen for a colon wall, outward for a solid ball).
struct Mesh {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;

  double area() const;
  // Volume enclosed by a closed mesh (positive when the normals point outward).
  double signed_volume() const;
};

// Extracts the surface s = iso of the trilinear field of the 12-bit voxel values (voxel12(hu)) over
// every cell of the renderer's support box, that is with the voxels just outside the volume
// reading 0 as the renderers read them. A corner is inside when its value is above iso.
//
// The case table is generated from one rule applied to each cube face: walking a face, every run
// of inside corners is cut off by one segment; a face with two diagonal inside corners therefore
// gets two segments, and since the rule reads only the face's own four corners, the two cells
// sharing a face cut it alike. For iso > 0 the mesh is closed: every edge is used by exactly two
// triangles, once in each direction. Vertices on a grid edge are shared by every cell around it.
// Parallel over z slabs (oneTBB, in the caller's arena); the output does not depend on the thread
// count.
Mesh marching_cubes(const Volume& volume, double iso);

// The number of triangles the table emits for a cube whose inside corners are the set bits of
// `inside` (bit k is corner (k & 1, (k >> 1) & 1, (k >> 2) & 1)). For tests.
int marching_cubes_case_triangles(int inside);

}  // namespace leapcast::software
