// The potential field of Hong et al. (Virtual Voyage, 1997): Ds, the distance to the wall (the
// same field the renderer leaps with), and Dt, the geodesic distance through the lumen to a target.
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "leapcast/fields.hpp"
#include "leapcast/nav/grid.hpp"

namespace leapcast::nav {

class PotentialField {
 public:
  // Computes Dt from the lumen voxel nearest to target_mm. Lumen = Ds > 0.
  PotentialField(std::shared_ptr<const DistanceField> ds, glm::dvec3 origin_mm,
                 glm::dvec3 target_mm);

  const GridView& ds() const { return ds_view_; }
  const GridView& dt() const { return dt_view_; }
  glm::dvec3 target_mm() const { return target_mm_; }
  // Geodesic distance to the target, mm (large off the lumen).
  double dt_at(const glm::dvec3& mm) const { return dt_view_.sample(mm, dt_fill_); }
  // Unit direction of steepest descent of Dt (toward the target through the lumen), or zero.
  glm::dvec3 toward_target(const glm::dvec3& mm) const;
  double max_dt() const { return max_dt_; }

 private:
  std::shared_ptr<const DistanceField> ds_;
  GridView ds_view_, dt_view_;
  std::vector<float> dt_;
  glm::dvec3 target_mm_;
  double max_dt_ = 0.0;
  double dt_fill_ = 0.0;
};

}  // namespace leapcast::nav
