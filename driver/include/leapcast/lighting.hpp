// Lighting and the per-scene effect set.
#pragma once

#include <string>

#include <glm/vec3.hpp>

namespace leapcast {

// A headlight at the eye shining along each ray, as an endoscope lights. With the light at the
// eye, the half vector equals the light vector, so Blinn-Phong specular is ks*|N.L|^shininess.
struct Lighting {
  double ambient = 0.15;
  double diffuse = 0.75;
  double specular = 0.25;
  double shininess = 24.0;

  // The one rule every backend and the scene file apply: ambient, diffuse and specular finite in
  // [0, 1], shininess finite in [1, 256]. Throws InputError naming the field.
  void validate() const;
};

enum class Shading { kNone, kDiffuse, kPhong };
// The headlight's shading of one sample in double precision, the rule the truth renderers
// apply (docs/rendering-model.md): c = |g.dir| / |g| (1 where the gradient g is zero), then each
// channel becomes min(channel * (ka + kd*c) + ks*c^shininess, 1); diffuse drops the ks term and
// kNone leaves the colour as it is. g and dir only need a common frame; dir is a unit vector.
void shade_headlight(const glm::dvec3& g, const glm::dvec3& dir, const Lighting& light,
                     Shading shading, double rgb[3]);

enum class Gradient {
  kCentral,  // central differences of the interpolated value at p +/- one voxel per axis
  kCell,     // analytic derivative of the trilinear cell (uses only the 8 corner voxels)
  // Trilinear interpolation of per-voxel 3x3x3 Sobel gradients (central difference along the
  // axis, [1 2 1] / 4 smoothing across it): smooths the stair-steps a thin partial-volume ramp
  // leaves in central-difference normals. Software and reference backends only (see
  // docs/image-quality.md); the fixed-point backends refuse it.
  kSobel,
};
enum class LeapMode {
  kPure,      // regular sampling from the eye
  kLossless,  // leap by whole steps with the safety margin: same image as pure, bit for bit
  kPaper,     // the paper's aggressive leap: the full interpolated distance, off the grid
  kZbuffer,   // the paper's comparator: rays start at the rasterised depth of a Marching Cubes
              // surface at the TF's transparency threshold (software backend only)
};
enum class InvalidLeapPolicy {
  kFallback,  // render pure and say so in the stats
  kRebuild,   // rebuild a transparent-space field for the TF and keep leaping
};

// The effects a scene asks for. Backends specialise on this set: a disabled effect costs no
// sample operations, simulated cycles or instantiated units.
struct Effects {
  Shading shading = Shading::kPhong;
  Gradient gradient = Gradient::kCentral;
  LeapMode leap = LeapMode::kLossless;
  double step_mm = 0.25;
  double early_termination = 0.95;  // stop a ray once its opacity reaches this; >= 1 disables
  InvalidLeapPolicy invalid_leap = InvalidLeapPolicy::kFallback;
  bool biopsy_reuse =
      false;  // start rays at the previous frame's first hit while only the TF changes
  // Prep-time reconstruction filter: a Gaussian of this sigma in mm (prep::prefilter_volume),
  // applied by the host to the volume before preprocessing; 0 = off. Backends ignore it: the
  // volume they are given is already filtered, which is why every backend supports it.
  double prefilter_mm = 0.0;
  // Prep-time resampling: every axis coarser than this many mm is resampled to it by a cubic
  // (Catmull-Rom) interpolant (prep::resample_volume), after the prefilter; 0 = off. Like the
  // prefilter it changes only the volume the backends are given (and its grid).
  double resample_mm = 0.0;

  // Throws InputError naming the bad field (step not finite or outside [0.01, 10] mm,
  // termination threshold outside (0, 1], prefilter outside [0, 5] mm, resample neither 0 nor
  // in [0.1, 5] mm).
  void validate() const;
};

std::string to_string(Shading s);
std::string to_string(Gradient g);
std::string to_string(LeapMode m);
// Parsers throw InputError listing the valid names.
Shading parse_shading(const std::string& s);
Gradient parse_gradient(const std::string& s);
LeapMode parse_leap_mode(const std::string& s);

}  // namespace leapcast
