#include "test_scene.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "leapcast/edt.hpp"

namespace leapcast::exact {

PipeScene make_pipe_scene(int n, int nz, double sp_xy, double sp_z, double radius_mm) {
  auto vol = std::make_shared<Volume>();
  vol->dims = {n, n, nz};
  vol->spacing_mm = {sp_xy, sp_xy, sp_z};
  vol->origin_mm = {0, 0, 0};
  vol->hu.resize(vol->voxel_count());
  const glm::dvec3 c{0.5 * (n - 1) * sp_xy, 0.5 * (n - 1) * sp_xy, 0.0};
  const double len = (nz - 1) * sp_z;
  const glm::dvec3 polyps[3] = {{c.x + radius_mm * 0.9, c.y, 0.3 * len},
                                {c.x, c.y - radius_mm * 0.9, 0.55 * len},
                                {c.x - radius_mm * 0.7, c.y + radius_mm * 0.7, 0.8 * len}};
  const double polyp_r = 0.2 * radius_mm;
  const double wall = 0.15 * radius_mm;
  std::vector<uint8_t> lumen(vol->voxel_count());
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const glm::dvec3 p = vol->world_of_index({x, y, z});
        const double r = std::hypot(p.x - c.x, p.y - c.y);
        // Signed distance into tissue: wall shell between radius and radius + wall, polyps.
        double tissue = std::min(r - radius_mm, radius_mm + wall - r);
        for (const auto& q : polyps) tissue = std::max(tissue, polyp_r - glm::length(p - q));
        const double t = std::clamp(0.5 + tissue / (2.0 * sp_xy), 0.0, 1.0);
        const size_t i = vol->index(x, y, z);
        vol->hu[i] = int16_t(std::lround(-1000.0 + t * 1100.0));
        lumen[i] = r < radius_mm && vol->hu[i] < -700 ? 1 : 0;
      }
    }
  }
  auto field = std::make_shared<DistanceField>();
  field->dims = vol->dims;
  field->spacing_mm = vol->spacing_mm;
  field->ds_mm = euclidean_distance_mm(lumen, vol->dims, vol->spacing_mm);
  field->lumen_threshold_hu = -700;
  int max_hu = Volume::kMinHu;
  for (size_t i = 0; i < lumen.size(); ++i) {
    if (lumen[i]) max_hu = std::max<int>(max_hu, vol->hu[i]);
  }
  field->lumen_max_hu = max_hu;
  field->kind = "lumen";
  PipeScene s;
  s.volume = vol;
  s.field = field;
  s.axis_start = {c.x, c.y, 0.0};
  s.axis_end = {c.x, c.y, len};
  s.radius_mm = radius_mm;
  return s;
}

}  // namespace leapcast::exact
