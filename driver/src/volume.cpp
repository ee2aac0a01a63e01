#include "leapcast/volume.hpp"

#include <cmath>

namespace leapcast {

void Volume::validate(const std::string& what) const {
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) {
    throw InputError(what + ": volume dimensions must be positive, got " + std::to_string(dims.x) +
                     "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z));
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(spacing_mm[a]) || spacing_mm[a] <= 0.0) {
      throw InputError(what + ": voxel spacing must be finite and positive, axis " +
                       std::to_string(a) + " is " + std::to_string(spacing_mm[a]));
    }
    if (!std::isfinite(origin_mm[a])) throw InputError(what + ": volume origin is not finite");
  }
  if (hu.size() != voxel_count()) {
    throw InputError(what + ": expected " + std::to_string(voxel_count()) + " voxels, have " +
                     std::to_string(hu.size()));
  }
}

}  // namespace leapcast
