// The pinhole camera of a frame.
#pragma once

#include <string>

#include <glm/vec3.hpp>

namespace leapcast {

// A perspective camera in world mm. fov_y_deg is the vertical field of view. Pixel (px, py) of a
// W x H image looks along normalize(forward + sx*right + sy*up) with
// sx = (2*(px+0.5)/W - 1) * tan(fov/2) * W/H and sy = (1 - 2*(py+0.5)/H) * tan(fov/2), where
// forward = normalize(look_at - position), right = normalize(cross(forward, up)) and
// up = cross(right, forward). Row 0 is the top of the image.
struct Camera {
  glm::dvec3 position{0.0, 0.0, 0.0};
  glm::dvec3 look_at{0.0, 0.0, 1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_y_deg = 90.0;

  // Throws InputError naming the problem: non-finite values, look_at == position, up parallel to
  // the view direction, or a field of view outside (0, 179] degrees.
  void validate() const;
};

// The orthonormal frame derived from a valid camera.
struct CameraBasis {
  glm::dvec3 forward, right, up;
  double tan_half_fov;
};
CameraBasis camera_basis(const Camera& camera);

}  // namespace leapcast
