// Pieces shared by the phantom generators: per-voxel noise, partial-volume blending, geometry
// scaling and the camera helper. Private to host/prep.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::prep::detail {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Unit-variance noise that depends only on (seed, voxel index), so any thread may compute any
// voxel. Irwin-Hall with four 16-bit uniforms from one hash: Gaussian to within a few percent in
// the tails, and far cheaper than Box-Muller for 10^8 voxels.
inline double voxel_noise(uint64_t seed_key, uint64_t index) {
  const uint64_t h = splitmix64(index ^ seed_key);
  double sum = 0.0;
  for (int k = 0; k < 4; ++k)
    sum += (static_cast<double>((h >> (16 * k)) & 0xFFFFu) + 0.5) / 65536.0;
  return (sum - 2.0) * 1.7320508075688772;  // sqrt(12 / 4)
}

// Fraction of a voxel covered by a shape whose signed distance (negative inside) at the voxel
// centre is sd: a linear ramp one ramp_mm wide centred on the surface, which stands in for the
// scanner's partial-volume blur and keeps gradients (and shading) smooth.
inline double coverage(double sd, double ramp_mm) {
  return std::clamp(0.5 - sd / ramp_mm, 0.0, 1.0);
}

// How a surface is blurred. Off (today's phantoms): the linear ramp one ramp_mm wide, whatever the
// surface's direction. Band-limited (PhantomOptions::scanner_psf_mm): the sharp step seen through
// an anisotropic Gaussian PSF of per-axis variance var. For a locally planar surface with unit
// normal n that is exactly a 1-D Gaussian blur along n of variance sum_i n_i^2 var_i, i.e. an erf
// profile in the signed distance; curvature and the products of layers are what it neglects
// (phantom_test checks it against a quadrature of the sharp field). reach is how far from a
// surface its cover still differs from 0 or 1: the generators skip shapes farther away than that.
struct Psf {
  double ramp_mm = 1.0;
  bool band_limited = false;
  glm::dvec3 var{0.0};
  double reach = 1.0;

  // The cover of a shape with signed distance sd (negative inside) whose gradient is grad (any
  // length; only its direction counts).
  double cover(double sd, const glm::dvec3& grad) const {
    if (!band_limited) return coverage(sd, ramp_mm);
    const glm::dvec3 g2 = grad * grad;
    const double n2 = g2.x + g2.y + g2.z;
    const double s2 = n2 > 0.0 ? (g2.x * var.x + g2.y * var.y + g2.z * var.z) / n2
                               : std::max({var.x, var.y, var.z});
    return 0.5 * std::erfc(sd / std::sqrt(2.0 * s2));
  }
};

// The PSF the options ask for on a grid of spacing sp with today's ramp ramp_mm. Off: reach is
// the ramp itself (what the generators always culled by, so today's bytes stay as they were).
// On: six sigmas of the widest axis, where the erf is within 1e-9 of 0 or 1.
Psf make_psf(const PhantomOptions& options, const glm::dvec3& sp, double ramp_mm);

inline double blend(double under, double over, double cover) {
  return under + (over - under) * cover;
}

inline int16_t to_hu(double value) {
  const double v =
      std::clamp(value, static_cast<double>(Volume::kMinHu), static_cast<double>(Volume::kMaxHu));
  return static_cast<int16_t>(std::floor(v + 0.5));
}

// The simple deterministic RNG the generators draw geometry from (polyp angles, pocket sites).
class GeometryRng {
 public:
  explicit GeometryRng(uint64_t seed) : state_(splitmix64(seed ^ 0x5EEDC0DEull)) {}
  double uniform() {
    state_ = splitmix64(state_);
    return static_cast<double>(state_ >> 11) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  uint64_t state_;
};

// Runs fn inside an arena of the requested size (0: all hardware threads).
void run_with_threads(int threads, const std::function<void()>& fn);

// A filter's float grid back into whole HU (to_hu), in parallel: the filters' last pass.
void store_hu(const std::vector<float>& grid, std::vector<int16_t>& hu);

// An up vector perpendicular to the view direction, close to +y (the phantoms' "up", against
// gravity), falling back to +z when looking along y.
glm::dvec3 up_for(const glm::dvec3& forward);

nlohmann::json to_json(const glm::dvec3& v);
nlohmann::json to_json(const glm::ivec3& v);
nlohmann::json to_json(const Camera& c);
// The PSF's FWHM per axis in mm, for the sidecar.
nlohmann::json psf_json(const Psf& psf);

Phantom make_pipe(const PhantomOptions& options, glm::ivec3 dims);
Phantom make_colon(const PhantomOptions& options, glm::ivec3 dims);

}  // namespace leapcast::prep::detail
