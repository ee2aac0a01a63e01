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

// Pre-integrated classification (Engel, Kraus, Ertl 2001): the ray segment of length step_mm
// between two samples, the value linear between `front` (nearer the eye) and `back`, absorbs
// and emits as the TF integrated along it, with the same per-mm opacity as post-classification
// (a sample of step d has alpha_d = 1 - (1 - alpha)^(d / 1 mm)). Returned: the segment's opacity
// and its colour, not premultiplied (the emitted colour divided by the opacity), so that
// compositing it exactly as one post-classified sample (C += (1 - A) alpha rgb) renders the
// segment. front == back gives the post-classified sample exactly. Evaluated by compositing the
// segment in sub-steps of at most 1 HU of value change (at most kMaxPreintegrationSubsteps),
// which converges to the integral; a segment over which the TF is transparent returns alpha 0.
struct SegmentColour {
  double r = 0.0, g = 0.0, b = 0.0, alpha = 0.0;
  // Where along the segment (0: front, 1: back) its opacity reaches half of `alpha`.
  double half_at = 1.0;
};
constexpr int kMaxPreintegrationSubsteps = 2048;
// With `light`, each sub-step's colour is passed to it (with the sub-step's position along the
// segment, 0 front to 1 back) and lit there before it is composited, so the segment comes out
// lit (no single gradient).
using SubstepLight = std::function<void(double along, double rgb[3])>;
SegmentColour preintegrate_segment(const TransferFunction& tf, double front, double back,
                                   double step_mm, const SubstepLight* light = nullptr);

// The highest per-mm opacity the TF reaches for a value in [min(a, b), max(a, b)]: it is
// piecewise linear, so the maximum is at an end or at a control point between them.
double max_alpha_between(const TransferFunction& tf, double a, double b);

enum class Classification {
  kPost,  // classify each sample (today's rule)
  // Pre-integrate each segment between consecutive samples (the first sample's segment is
  // constant at its value) and shade it with the back sample's gradient.
  kPreintegratedBack,
  // As kPreintegratedBack, shaded with the gradient at the segment's midpoint.
  kPreintegratedMid,
  // As kPreintegratedBack, shaded with the gradient where the segment's opacity reaches half of
  // its total (SegmentColour::half_at): where it shows its surface.
  kPreintegratedHalf,
  // Each sub-step lit with the gradient interpolated linearly between the segment's front and
  // back samples' (the interpolated pre-integrated lighting of Lum, Wilson, Ma 2004), computed
  // here rather than tabulated: whether the lighting's sampling is what remains.
  kPreintegratedLit,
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
  Classification classification = Classification::kPost;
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
