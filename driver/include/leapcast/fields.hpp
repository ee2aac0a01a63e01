// The potential-field part that both the camera and the renderer use: the lumen distance Ds.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/volume.hpp"

namespace leapcast {

// Ds on the volume grid. ds_mm[v] is the Euclidean distance in mm from the centre of lumen voxel v
// to the centre of the nearest non-lumen voxel of the volume; it is 0 on and beyond the wall.
// Voxels outside the volume are not counted as wall (they read as air, HU -1024).
struct DistanceField {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing_mm{1.0, 1.0, 1.0};
  std::vector<float> ds_mm;

  // The highest CT value of any voxel counted as lumen when Ds was built. Leaping with this field
  // is lossless exactly when the transfer function is fully transparent for every value up to and
  // including this one (see TransferFunction::transparent_up_to).
  int lumen_max_hu = Volume::kMinHu;
  // The air threshold the lumen was segmented with (informational; lumen_max_hu is what counts).
  int lumen_threshold_hu = -700;
  // Where the field came from: "lumen" (prep: connected lumen) or "transparent" (rebuilt by a
  // renderer for a TF: every voxel the TF makes transparent).
  std::string kind = "lumen";

  float at(int x, int y, int z) const {
    return ds_mm[(static_cast<size_t>(z) * dims.y + y) * dims.x + x];
  }
};

}  // namespace leapcast
