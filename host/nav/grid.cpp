#include "leapcast/nav/grid.hpp"

#include <cmath>

namespace leapcast::nav {

glm::ivec3 GridView::nearest_voxel(const glm::dvec3& mm) const {
  const glm::dvec3 f = to_index(mm);
  return {int(std::floor(f.x + 0.5)), int(std::floor(f.y + 0.5)), int(std::floor(f.z + 0.5))};
}

double GridView::sample(const glm::dvec3& mm, double outside) const {
  const glm::dvec3 f = to_index(mm);
  const glm::dvec3 fl = glm::floor(f);
  const glm::ivec3 b(fl);
  const glm::dvec3 t = f - fl;
  double acc = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::ivec3 v = b + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const double w = ((c & 1) ? t.x : 1.0 - t.x) * (((c >> 1) & 1) ? t.y : 1.0 - t.y) *
                     (((c >> 2) & 1) ? t.z : 1.0 - t.z);
    if (w == 0.0) continue;
    acc += w * (contains(v) ? double(data[index(v.x, v.y, v.z)]) : outside);
  }
  return acc;
}

glm::dvec3 GridView::gradient(const glm::dvec3& mm, double outside) const {
  glm::dvec3 g;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 d(0.0);
    d[a] = 0.5 * spacing_mm[a];
    g[a] = (sample(mm + d, outside) - sample(mm - d, outside)) / (2.0 * d[a]);
  }
  return g;
}

}  // namespace leapcast::nav
