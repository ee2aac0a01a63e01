// Shortest paths through the lumen on the voxel grid: the geodesic distance Dt and the penalised
// distance the centerline follows.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "leapcast/fields.hpp"

namespace leapcast::nav {

inline constexpr float kUnreached = std::numeric_limits<float>::infinity();

struct GeodesicOptions {
  // Edge weight = length_mm * (ds_ref / (Ds_edge + eps_mm))^penalty_power, with Ds_edge the smaller
  // Ds of the two voxels and ds_ref the field's maximum. 0 gives the plain geodesic length.
  double penalty_power = 0.0;
  double eps_mm = 0.5;
  // Only voxels with Ds >= this are passable (Ds > 0 is the lumen itself).
  double min_ds_mm = 0.0;
  bool keep_parents = false;
};

struct GeodesicResult {
  std::vector<float> dist;  // per voxel; kUnreached where not passable or not reached
  std::vector<uint8_t>
      parent;  // with keep_parents: neighbour code (0..25) toward the source, 255 at sources
  uint32_t farthest = 0;  // the reached voxel with the largest dist
  size_t reached = 0;
};

// Dijkstra over the 26-neighbourhood with anisotropic edge lengths from the field's spacing.
// Throws InputError if no source is passable.
GeodesicResult geodesic(const DistanceField& ds, const std::vector<glm::ivec3>& sources,
                        const GeodesicOptions& options = {});

// The voxel path from `voxel` back to a source along the stored parents.
std::vector<glm::ivec3> trace_parents(const DistanceField& ds, const GeodesicResult& r,
                                      glm::ivec3 voxel);

glm::ivec3 voxel_of_index(const glm::ivec3& dims, uint32_t index);

}  // namespace leapcast::nav
