#include "leapcast/camera.hpp"

#include <cmath>

#include <glm/geometric.hpp>

#include "leapcast/volume.hpp"

namespace leapcast {

namespace {
bool finite3(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

void Camera::validate() const {
  if (!finite3(position)) throw InputError("camera: position is not finite");
  if (!finite3(look_at)) throw InputError("camera: look_at is not finite");
  if (!finite3(up)) throw InputError("camera: up is not finite");
  if (!std::isfinite(fov_y_deg) || fov_y_deg <= 0.0 || fov_y_deg > 179.0) {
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
  b.tan_half_fov = std::tan(camera.fov_y_deg * 0.5 * 3.14159265358979323846 / 180.0);
  return b;
}

}  // namespace leapcast
