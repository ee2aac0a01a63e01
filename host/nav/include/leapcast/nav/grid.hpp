// Sampling a scalar field stored on the volume grid (Ds, Dt) at arbitrary world positions.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "leapcast/fields.hpp"

namespace leapcast::nav {

// A non-owning view of a float field on a grid with voxel (i, j, k) at origin + (i, j, k) *
// spacing.
struct GridView {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing_mm{1.0, 1.0, 1.0};
  glm::dvec3 origin_mm{0.0, 0.0, 0.0};
  const float* data = nullptr;

  size_t index(int x, int y, int z) const {
    return (size_t(z) * size_t(dims.y) + size_t(y)) * size_t(dims.x) + size_t(x);
  }
  bool contains(const glm::ivec3& v) const {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims.x && v.y < dims.y && v.z < dims.z;
  }
  glm::dvec3 to_index(const glm::dvec3& mm) const { return (mm - origin_mm) / spacing_mm; }
  glm::dvec3 to_world(const glm::dvec3& ijk) const { return origin_mm + ijk * spacing_mm; }
  // The voxel whose centre is nearest to a world position.
  glm::ivec3 nearest_voxel(const glm::dvec3& mm) const;
  // Trilinear value at a world position; positions off the grid read `outside`.
  double sample(const glm::dvec3& mm, double outside = 0.0) const;
  // Central-difference gradient of sample() in value per mm, with a half-voxel stencil.
  glm::dvec3 gradient(const glm::dvec3& mm, double outside = 0.0) const;
};

inline GridView view_of(const DistanceField& f, glm::dvec3 origin_mm) {
  return GridView{f.dims, f.spacing_mm, origin_mm, f.ds_mm.data()};
}

}  // namespace leapcast::nav
