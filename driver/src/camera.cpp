#include "leapcast/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "leapcast/volume.hpp"

namespace leapcast {

namespace {
bool finite3(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

const char* to_string(Projection p) {
  return p == Projection::kOrthographic ? "orthographic" : "perspective";
}

void Camera::validate() const {
  if (!finite3(position)) throw InputError("camera: position is not finite");
  if (!finite3(look_at)) throw InputError("camera: look_at is not finite");
  if (!finite3(up)) throw InputError("camera: up is not finite");
  if (projection == Projection::kOrthographic) {
    if (!std::isfinite(ortho_height_mm) || ortho_height_mm <= 0.0) {
      throw InputError("camera: ortho_height_mm must be a finite number > 0, got " +
                       std::to_string(ortho_height_mm));
    }
  } else if (!std::isfinite(fov_y_deg) || fov_y_deg <= 0.0 || fov_y_deg > 179.0) {
    throw InputError("camera: fov_y_deg must be in (0, 179], got " + std::to_string(fov_y_deg));
  }
  const glm::dvec3 f = look_at - position;
  if (glm::length(f) < 1e-9) throw InputError("camera: look_at equals position");
  if (glm::length(glm::cross(glm::normalize(f), up)) < 1e-6) {
    throw InputError("camera: up is parallel to the view direction (or zero)");
  }
}

CameraBasis camera_basis(const Camera& camera) {
  camera.validate();
  CameraBasis b;
  b.forward = glm::normalize(camera.look_at - camera.position);
  b.right = glm::normalize(glm::cross(b.forward, camera.up));
  b.up = glm::cross(b.right, b.forward);
  b.ortho = camera.projection == Projection::kOrthographic;
  b.tan_half_fov =
      b.ortho ? 0.0 : std::tan(camera.fov_y_deg * 0.5 * 3.14159265358979323846 / 180.0);
  b.half_height_mm = b.ortho ? 0.5 * camera.ortho_height_mm : 0.0;
  b.position = camera.position;
  return b;
}

PixelRay pixel_ray(const CameraBasis& b, int px, int py, int width, int height) {
  const double aspect = double(width) / double(height);
  const double ux = 2.0 * (px + 0.5) / width - 1.0, uy = 1.0 - 2.0 * (py + 0.5) / height;
  if (b.ortho) {
    const double sx = ux * b.half_height_mm * aspect, sy = uy * b.half_height_mm;
    return {b.position + sx * b.right + sy * b.up, b.forward};
  }
  // The same operations in the same order as the software backend's make_ray.
  const double sx = ux * b.tan_half_fov * aspect, sy = uy * b.tan_half_fov;
  return {b.position, glm::normalize(b.forward + sx * b.right + sy * b.up)};
}

StepRange steps_inside(const glm::dvec3& eye, const glm::dvec3& dir, double step,
                       const glm::dvec3& lo, const glm::dvec3& hi) {
  const auto inside = [&](const glm::dvec3& q) {
    return q.x > lo.x && q.x < hi.x && q.y > lo.y && q.y < hi.y && q.z > lo.z && q.z < hi.z;
  };
  // The slab test gives the parameter interval; rounding can put its end samples on the box's
  // faces, so those are tested one by one.
  double tmin = 0.0, tmax = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0) {
      if (!(eye[a] > lo[a] && eye[a] < hi[a])) return {};
      continue;
    }
    double t1 = (lo[a] - eye[a]) / dir[a], t2 = (hi[a] - eye[a]) / dir[a];
    if (t1 > t2) std::swap(t1, t2);
    tmin = std::max(tmin, t1);
    tmax = std::min(tmax, t2);
  }
  if (!(tmin <= tmax)) return {};
  const auto pos = [&](int64_t i) { return eye + (double(i) * step) * dir; };
  StepRange r{int64_t(std::ceil(tmin / step)), int64_t(std::floor(tmax / step))};
  while (r.first <= r.last && !inside(pos(r.first))) ++r.first;
  while (r.last >= r.first && !inside(pos(r.last))) --r.last;
  return r;
}

}  // namespace leapcast
