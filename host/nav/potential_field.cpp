#include "leapcast/nav/potential_field.hpp"

#include <algorithm>

#include "leapcast/nav/geodesic.hpp"

namespace leapcast::nav {

PotentialField::PotentialField(std::shared_ptr<const DistanceField> ds, glm::dvec3 origin_mm,
                               glm::dvec3 target_mm)
    : ds_(std::move(ds)), target_mm_(target_mm) {
  if (!ds_) throw InputError("potential field: no distance field");
  ds_view_ = view_of(*ds_, origin_mm);
  glm::ivec3 t = ds_view_.nearest_voxel(target_mm);
  t = glm::clamp(t, glm::ivec3(0), ds_->dims - 1);
  if (ds_->at(t.x, t.y, t.z) <= 0.0f) {
    // The target may sit on the wall; take the deepest lumen voxel in a small neighbourhood.
    float best = 0.0f;
    glm::ivec3 bt = t;
    for (int dz = -3; dz <= 3; ++dz)
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const glm::ivec3 v = t + glm::ivec3(dx, dy, dz);
          if (!ds_view_.contains(v)) continue;
          if (ds_->at(v.x, v.y, v.z) > best) {
            best = ds_->at(v.x, v.y, v.z);
            bt = v;
          }
        }
    if (best <= 0.0f) throw InputError("potential field: the target is not inside the lumen");
    t = bt;
  }
  GeodesicResult g = geodesic(*ds_, {t});
  dt_ = std::move(g.dist);
  for (float d : dt_)
    if (d != kUnreached) max_dt_ = std::max(max_dt_, double(d));
  // Off the lumen Dt is undefined; one layer of wall voxels gets the smallest neighbour value
  // plus the step, the rest a value above every lumen value, so trilinear gradients near the wall
  // still point along the lumen and never out of it.
  dt_fill_ = max_dt_ + 10.0 * glm::length(ds_->spacing_mm);
  const glm::ivec3 dims = ds_->dims;
  std::vector<float> filled = dt_;
  for (float& d : filled)
    if (d == kUnreached) d = float(dt_fill_);
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        const float d = dt_[ds_view_.index(x, y, z)];
        if (d == kUnreached) continue;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const glm::ivec3 v(x + dx, y + dy, z + dz);
              if (!ds_view_.contains(v)) continue;
              const size_t j = ds_view_.index(v.x, v.y, v.z);
              if (dt_[j] != kUnreached) continue;
              const double e = glm::length(glm::dvec3(dx, dy, dz) * ds_->spacing_mm);
              filled[j] = std::min(filled[j], float(double(d) + e));
            }
      }
  dt_ = std::move(filled);
  dt_view_ = GridView{dims, ds_->spacing_mm, origin_mm, dt_.data()};
}

glm::dvec3 PotentialField::toward_target(const glm::dvec3& mm) const {
  const glm::dvec3 g = dt_view_.gradient(mm, dt_fill_);
  const double len = glm::length(g);
  return len > 1e-9 ? -g / len : glm::dvec3(0.0);
}

}  // namespace leapcast::nav
