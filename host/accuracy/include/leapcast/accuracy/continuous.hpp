// The continuous truth: the rendering model (docs/rendering-model.md) applied to the object
// itself rather than to its voxels, so that reconstruction error (trilinear interpolation,
// central differences, partial-volume ramps on thick slices) shows, not only numerical error.
#pragma once

#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/renderer.hpp"

namespace leapcast::accuracy {

// HU at a world point (mm); called from several threads at once.
using HuField = std::function<double(const glm::dvec3& world_mm)>;
// The gradient of a field at a world point, in HU per mm.
using GradientField = std::function<glm::dvec3(const glm::dvec3& world_mm)>;

// Where a ray's opacity first reaches one half (the surface it shows), for the error
// decomposition (docs/image-quality.md): depth along the ray in mm (+inf: never) and the
// gradient the shading used at that sample.
struct RayHit {
  double depth_mm = 0.0;
  glm::dvec3 gradient{0.0};
  bool hit = false;
};

struct ContinuousOptions {
  double step_mm = 0.03125;
  // Gradients are central differences of the field itself at +-h mm along each world axis.
  double gradient_h_mm = 0.02;
  // Stop once A >= this, as the reference backend's "early_termination" (1: run until opaque).
  double early_termination = 1.0;
  int threads = 0;
  // Set: the shading's gradient comes from here instead of differences of the field, so a
  // rendering can take its geometry from one field and its normals from another.
  GradientField gradient;
  // Set: filled with one RayHit per pixel, row-major.
  std::vector<RayHit>* hits = nullptr;
};

// As the reference backend renders `grid` (the same camera, TF with opacity corrected for the
// step, headlight, compositing, and the same ray extent: the box of index space (-1, dims)), but
// every sample reads `hu` at its world position, clamped to the 12-bit range. The grid's voxels
// are not read; only its dims, spacing and origin. effects.shading and the camera are used; the
// gradient, leap and early-termination effects are not (see options).
Image render_continuous(const HuField& hu, const Volume& grid, const Camera& camera,
                        const TransferFunction& tf, const Lighting& lighting,
                        const Effects& effects, int width, int height,
                        const ContinuousOptions& options = {});

}  // namespace leapcast::accuracy
