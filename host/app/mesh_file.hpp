// The Marching Cubes mesh as a file: binary little-endian PLY in world mm.
#pragma once

#include <string>

#include "leapcast/surface.hpp"

namespace leapcast::app {

// The whole file's bytes (header, float xyz per vertex, a uchar 3 + int32 indices per face).
std::string mesh_ply(const SurfaceMesh& mesh);

}  // namespace leapcast::app
