// Planned fly-throughs: cameras evenly spaced along a path, looking ahead along it, with a
// rotation-minimising up vector so the view does not roll.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "leapcast/camera.hpp"

namespace leapcast::nav {

struct FlightOptions {
  int frames = 200;
  bool reverse = false;        // retrograde: from the path's end to its start
  double look_ahead_mm = 8.0;  // the view direction is the chord to the point this far ahead
  double fov_y_deg = 90.0;
  glm::dvec3 initial_up{0.0, 1.0, 0.0};
};

// Throws InputError for a path shorter than two distinct points or frames < 1.
std::vector<Camera> plan_flight(const std::vector<glm::dvec3>& path_mm,
                                const FlightOptions& options);

}  // namespace leapcast::nav
