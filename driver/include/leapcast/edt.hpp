// Exact Euclidean distance transform on an anisotropic grid.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {

// Progress callback: fraction done in [0, 1]. May be empty.
using ProgressFn = std::function<void(double)>;

// For every voxel with inside[v] != 0, the exact distance in mm from its centre to the centre of
// the nearest voxel with inside == 0; 0 where inside == 0. If no voxel is outside, every distance
// is +infinity clamped to the largest float. Separable and O(N) (squared-distance lower envelope
// per axis, after Saito-Toriwaki / Felzenszwalb-Huttenlocher), threaded over lines with oneTBB.
std::vector<float> euclidean_distance_mm(const std::vector<uint8_t>& inside, glm::ivec3 dims,
                                         glm::dvec3 spacing_mm, const ProgressFn& progress = {});

// Ds for a leap that is valid under a given transfer function: every voxel whose 12-bit value is
// at most max_transparent_value counts as empty. Used when a TF edit invalidates the lumen field.
DistanceField transparent_space_field(const Volume& volume, int max_transparent_hu);

}  // namespace leapcast
