// Synthetic CT volumes with known geometry: the paper's plastic pipe and a colon-like abdomen.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::prep {

struct PhantomOptions {
  std::string kind = "pipe";  // one of phantom_kinds()
  uint64_t seed = 1;
  // Grid size; {0, 0, 0} means the kind's paper-sized default (default_phantom_dims). The voxel
  // spacing is always the kind's own; a smaller grid shrinks the geometry (see README.md).
  glm::ivec3 dims{0, 0, 0};
  double noise_sigma_hu = 15.0;
  // false: the colon's pool is air, the phantom otherwise the same voxel for voxel (noise too), so
  // it is what electronic cleansing (cleanse.hpp) should give. The pipe has no pool.
  bool tagged_fluid = true;
  // The scanner's point-spread function as a Gaussian's FWHM in mm per axis (0 on an axis: that
  // axis's voxel spacing). Set, the phantom is band-limited: every surface is the sharp object
  // convolved with that PSF (an erf profile across it), and hu_at is that same smooth field, the
  // object the scanner saw (docs/image-quality.md). Unset: today's linear ramp one mean voxel
  // spacing wide, byte for byte as before.
  std::optional<glm::dvec3> scanner_psf_mm;
  int threads = 0;  // 0: all hardware threads. The bytes produced never depend on it.
};

struct PhantomPolyp {
  glm::dvec3 centre_mm;  // world mm; the voxel nearest to it is polyp tissue
  double radius_mm;
  int hu;
};

struct Phantom {
  Volume volume;
  // Everything the generator placed: kind, seed, size, spacing, tissue values, lumen path and
  // radii, polyps, fluid pool, gas pockets, the suggested camera.
  nlohmann::json sidecar;
  Camera camera;  // inside the lumen, looking along it
  // Ground-truth lumen centre line in world mm, from one end of the lumen to the other, with
  // vertices about one to two millimetres apart.
  std::vector<glm::dvec3> lumen_path_mm;
  std::vector<PhantomPolyp> polyps;
  // The continuous object: the HU value at any world point (mm), before voxelisation, rounding
  // and noise. At a voxel centre it is the voxel's value before noise (to within the rounding to
  // whole HU). Safe to call from several threads; keeps what it needs alive by itself.
  std::function<double(const glm::dvec3& world_mm)> hu_at;
};

// "pipe": the paper's phantom, 512x512x107 at 0.5x0.5x1.0 mm. A straight capped plastic pipe
// along z (inner radius 20 mm, 3 mm wall, +150 HU) in air, with three rubber polyps (+50 HU).
// "colon": a 512x512x411 abdomen at 0.7x0.7x1.0 mm: a twisted colon with haustral folds, six
// polyps, a tagged-fluid pool, fat, soft tissue, a spine, small-bowel gas, air around the body.
// Throws InputError for an unknown kind, non-positive dims or a grid too small to hold the
// geometry.
Phantom make_phantom(const PhantomOptions& options);

std::vector<std::string> phantom_kinds();
glm::ivec3 default_phantom_dims(const std::string& kind);
glm::dvec3 phantom_spacing_mm(const std::string& kind);

}  // namespace leapcast::prep
