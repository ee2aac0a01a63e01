// Marching Cubes over a CT volume (the public extract_surface() of leapcast/surface.hpp): the
// backend-internal part, its case table, for tests.
#pragma once

#include "leapcast/surface.hpp"

namespace leapcast::software {

// The number of triangles the table emits for a cube whose inside corners are the set bits of
// `inside` (bit k is corner (k & 1, (k >> 1) & 1, (k >> 2) & 1)). For tests.
int marching_cubes_case_triangles(int inside);

}  // namespace leapcast::software
