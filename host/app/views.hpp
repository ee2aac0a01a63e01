// Standard views inside the phantoms, shared by the demo and the benchmark so both look at the
// same places.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/prep/phantom.hpp"

namespace leapcast::app {

// A camera on a centre line at fraction f of its length, looking ahead_mm further along it.
Camera camera_on_path(const std::vector<glm::dvec3>& path, double f, double ahead_mm);

struct NamedView {
  std::string name;
  Camera camera;
};
// The pipe: looking down it from the suggested camera. The colon: three places along its path.
std::vector<NamedView> phantom_views(const std::string& kind, const prep::Phantom& phantom);

}  // namespace leapcast::app
