// Scene loading for the navigation commands (fly, view): they always need Ds, even for a scene
// that renders pure, because the camera and the centerline are driven by it.
#pragma once

#include "session.hpp"

namespace leapcast::app {

LoadedScene load_nav_scene(const scene::Scene& s, Progress& progress, int threads);

}  // namespace leapcast::app
