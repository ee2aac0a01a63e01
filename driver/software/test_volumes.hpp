// Small analytic phantoms for the software backend's tests and bench (not for production use).
#pragma once

#include <memory>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::software::testing {

// A straight tube along z through the whole volume: air lumen of radius `radius_mm`, a 1 mm
// partial-volume ramp, a soft-tissue wall 3 mm thick, fat outside, and two small spherical
// "polyps" on the inner wall. The tube axis is the volume's centre line in x and y.
struct TubeSpec {
  glm::ivec3 dims{64, 64, 96};
  glm::dvec3 spacing_mm{0.6, 0.6, 1.0};
  double radius_mm = 12.0;
};

struct Scene {
  std::shared_ptr<Volume> volume;
  std::shared_ptr<DistanceField> field;  // Ds of the lumen (voxels <= -700 HU inside the wall)
  glm::dvec3 axis_mm;                    // a point on the tube axis (its x and y)
  double radius_mm = 0.0;
};

Scene make_tube(const TubeSpec& spec = {});

// Ds for an arbitrary lumen mask over `volume`, with lumen_max_hu taken from the mask.
std::shared_ptr<DistanceField> lumen_field(const Volume& volume, const std::vector<uint8_t>& lumen);

}  // namespace leapcast::software::testing
