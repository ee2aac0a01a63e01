// The camera of a frame: a pinhole (perspective) or a parallel (orthographic) projection.
#pragma once

#include <cstdint>
#include <string>

#include <glm/vec3.hpp>

namespace leapcast {

enum class Projection { kPerspective, kOrthographic };

// Returns "perspective" or "orthographic".
const char* to_string(Projection p);

// A camera in world mm, forward = normalize(look_at - position), right = normalize(cross(forward,
// up)) and up = cross(right, forward). For pixel (px, py) of a W x H image (row 0 at the top) let
// sx = (2*(px+0.5)/W - 1) * W/H and sy = 1 - 2*(py+0.5)/H.
// - perspective: the ray starts at position and looks along
//   normalize(forward + k*(sx*right + sy*up)), k = tan(fov_y_deg/2);
// - orthographic: the ray starts at position + k*(sx*right + sy*up), k = ortho_height_mm/2, and
//   looks along forward; rays are parallel and the view is ortho_height_mm tall.
struct Camera {
  glm::dvec3 position{0.0, 0.0, 0.0};
  glm::dvec3 look_at{0.0, 0.0, 1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_y_deg = 90.0;  // perspective only
  Projection projection = Projection::kPerspective;
  double ortho_height_mm = 100.0;  // orthographic only

  // Throws InputError naming the problem: non-finite values, look_at == position, up parallel to
  // the view direction, a field of view outside (0, 179] degrees, or (orthographic) a view
  // height that is not a finite number > 0.
  void validate() const;

  bool operator==(const Camera&) const = default;
};

// The orthonormal frame derived from a valid camera.
struct CameraBasis {
  glm::dvec3 forward, right, up;
  double tan_half_fov;          // perspective: tan(fov_y/2)
  bool ortho = false;           // orthographic projection
  double half_height_mm = 0.0;  // orthographic: ortho_height_mm / 2
  glm::dvec3 position{0.0};     // the camera position, world mm
};
CameraBasis camera_basis(const Camera& camera);

// A pixel's ray in world mm, as the Camera comment defines it: origin and unit direction.
struct PixelRay {
  glm::dvec3 origin, dir;
};
PixelRay pixel_ray(const CameraBasis& basis, int px, int py, int width, int height);

// The sample indices of a ray stepped in index space: sample i lies at eye + i*step*dir (eye and
// dir in voxel index units, step > 0). Returns the first and last i >= 0 whose sample lies
// strictly inside the box (lo, hi), or first > last if none does. Both truth renderers (the
// reference backend and host/accuracy's continuous truth) clip their rays with it.
struct StepRange {
  int64_t first = 0, last = -1;
};
StepRange steps_inside(const glm::dvec3& eye, const glm::dvec3& dir, double step,
                       const glm::dvec3& lo, const glm::dvec3& hi);

}  // namespace leapcast
