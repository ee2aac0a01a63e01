#include "test_volumes.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "leapcast/edt.hpp"

namespace leapcast::software::testing {

std::shared_ptr<DistanceField> lumen_field(const Volume& volume,
                                           const std::vector<uint8_t>& lumen) {
  auto field = std::make_shared<DistanceField>();
  field->dims = volume.dims;
  field->spacing_mm = volume.spacing_mm;
  field->ds_mm = euclidean_distance_mm(lumen, volume.dims, volume.spacing_mm);
  field->lumen_max_hu = Volume::kMinHu;
  for (size_t i = 0; i < lumen.size(); ++i) {
    if (lumen[i]) field->lumen_max_hu = std::max<int>(field->lumen_max_hu, volume.hu[i]);
  }
  field->lumen_threshold_hu = -700;
  field->kind = "lumen";
  return field;
}

Scene make_tube(const TubeSpec& spec) {
  Scene scene;
  auto vol = std::make_shared<Volume>();
  vol->dims = spec.dims;
  vol->spacing_mm = spec.spacing_mm;
  vol->origin_mm = {0.0, 0.0, 0.0};
  vol->hu.resize(vol->voxel_count());
  const glm::dvec3 extent = glm::dvec3(spec.dims - glm::ivec3(1)) * spec.spacing_mm;
  const glm::dvec2 axis(extent.x * 0.5, extent.y * 0.5);
  const double r_lumen = spec.radius_mm;
  // Polyps: spheres centred just outside the lumen surface, so a cap bulges into the lumen.
  const glm::dvec3 polyps[2] = {{axis.x + r_lumen, axis.y, extent.z * 0.4},
                                {axis.x, axis.y - r_lumen, extent.z * 0.7}};
  const double polyp_r[2] = {3.0, 2.0};
  std::vector<uint8_t> lumen(vol->voxel_count(), 0);
  for (int z = 0; z < spec.dims.z; ++z) {
    for (int y = 0; y < spec.dims.y; ++y) {
      for (int x = 0; x < spec.dims.x; ++x) {
        const glm::dvec3 p = glm::dvec3(x, y, z) * spec.spacing_mm;
        const double r = glm::length(glm::dvec2(p.x, p.y) - axis);
        // Signed depth into tissue: the tube wall, or the nearest polyp if it reaches further in.
        double depth = r - r_lumen;
        for (int k = 0; k < 2; ++k) {
          depth = std::max(depth, polyp_r[k] - glm::length(p - polyps[k]));
        }
        double hu;
        if (depth <= 0.0) {
          hu = -1000.0;
        } else if (depth < 1.0) {
          hu = -1000.0 + depth * 1040.0;  // partial volume up to the wall
        } else if (depth < 4.0) {
          hu = 40.0;
        } else {
          hu = -100.0;
        }
        const size_t i = vol->index(x, y, z);
        vol->hu[i] = static_cast<int16_t>(std::lround(hu));
        lumen[i] = (hu <= -700.0 && depth < 1.0) ? 1 : 0;
      }
    }
  }
  scene.field = lumen_field(*vol, lumen);
  scene.volume = vol;
  scene.axis_mm = {axis.x, axis.y, 0.0};
  scene.radius_mm = r_lumen;
  return scene;
}

}  // namespace leapcast::software::testing
