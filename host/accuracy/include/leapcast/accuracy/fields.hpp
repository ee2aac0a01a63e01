// Voxel grids read back as continuous fields, for the error decomposition and the upper bound of
// docs/image-quality.md: the renderers' trilinear reconstruction and its central gradient in
// double precision, per-sample cubic interpolants no renderer has yet, and a finer grid of the
// continuous object voxelised lazily (only the bricks a ray reaches), so that a 4x finer grid of
// a 13 M voxel phantom fits in memory.
#pragma once

#include <memory>

#include "leapcast/accuracy/continuous.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::accuracy {

enum class Interpolant { kTrilinear, kCatmullRom, kBSpline };

// The volume's voxels interpolated at a world point, with the rendering model's rule that voxels
// outside the volume read air (HU -1024). kBSpline interpolates (its prefilter makes the cubic
// B-spline pass through every voxel value); kCatmullRom interpolates by construction.
HuField voxel_field(std::shared_ptr<const Volume> volume, Interpolant interpolant);

// The rendering model's `central` gradient of any field on a grid of that spacing: differences
// of the field at +-1 voxel along each axis over 2 spacing.
GradientField central_gradient(HuField field, const glm::dvec3& spacing_mm);

// The continuous object voxelised `factor` times finer than `grid` on every axis (the same first
// voxel centre, spacing / factor, whole HU, no noise) and read trilinearly. Voxels are computed on
// first use in 8^3 bricks and kept, so only the space rays reach costs time and memory.
struct FineGrid {
  HuField value;
  glm::dvec3 spacing_mm;
  std::shared_ptr<void> keep;  // the brick cache
};
FineGrid fine_grid_field(HuField continuous, const Volume& grid, int factor);

}  // namespace leapcast::accuracy
