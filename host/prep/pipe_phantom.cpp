// The paper's phantom: a plastic pipe of 20 mm inner radius with three small rubber polyps.
//
// The pipe runs along z through the whole volume and is closed by a plastic cap at each end, so
// its lumen is one enclosed air component, separate from the air around the pipe (which touches
// the x/y faces of the volume). That is what lets the automatic lumen seed find it.

#include <cmath>
#include <numbers>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "leapcast/huge_pages.hpp"
#include "phantom_detail.hpp"

namespace leapcast::prep::detail {

namespace {

constexpr int kAirHu = -1000;
constexpr int kPlasticHu = 150;
constexpr int kRubberHu = 50;
constexpr double kDefaultRadiusMm = 20.0;
constexpr double kDefaultWallMm = 3.0;
constexpr double kCapMm = 3.0;
constexpr double kDefaultPolypRadiiMm[3] = {2.0, 3.0, 4.0};
constexpr double kPolypAxialFraction[3] = {0.3, 0.5, 0.7};
constexpr double kPolypAngleDeg[3] = {30.0, 150.0, 270.0};
// A polyp's centre sits this fraction of its radius inside the lumen, so it bulges a little
// more than a hemisphere and its centre voxel is unambiguously rubber.
constexpr double kPolypInset = 0.4;

}  // namespace

Phantom make_pipe(const PhantomOptions& options, glm::ivec3 dims) {
  const glm::dvec3 sp = phantom_spacing_mm("pipe");
  const glm::ivec3 full = default_phantom_dims("pipe");
  const glm::dvec3 extent = glm::dvec3(dims - 1) * sp;
  // In-plane geometry shrinks with the smaller in-plane size; the pipe's length is the grid's.
  const double g = std::min(
      1.0, std::min(static_cast<double>(dims.x) / full.x, static_cast<double>(dims.y) / full.y));
  const double radius = std::max(kDefaultRadiusMm * g, 6.0 * sp.x);
  const double wall = std::max(kDefaultWallMm * g, 2.0 * sp.x);
  const double cap = std::max(kCapMm, 2.0 * sp.z);
  const double cx = extent.x / 2.0, cy = extent.y / 2.0;
  const double z_lo = cap, z_hi = extent.z - cap;
  if (radius + wall + 2.0 * sp.x > std::min(cx, cy) || z_hi - z_lo < 10.0) {
    throw InputError("pipe phantom: grid " + std::to_string(dims.x) + "x" + std::to_string(dims.y) +
                     "x" + std::to_string(dims.z) +
                     " is too small for a pipe of radius >= 6 voxels");
  }
  const double ramp = (sp.x + sp.y + sp.z) / 3.0;

  Phantom out;
  for (int i = 0; i < 3; ++i) {
    const double rp = std::max(kDefaultPolypRadiiMm[i] * g, 2.0 * sp.x);
    const double a = kPolypAngleDeg[i] * std::numbers::pi / 180.0;
    const double rc = radius - kPolypInset * rp;
    out.polyps.push_back({{cx + rc * std::cos(a), cy + rc * std::sin(a),
                           z_lo + kPolypAxialFraction[i] * (z_hi - z_lo)},
                          rp,
                          kRubberHu});
  }

  Volume& v = out.volume;
  v.dims = dims;
  v.spacing_mm = sp;
  v.origin_mm = {0.0, 0.0, 0.0};
  v.hu = zeroed<int16_t>(v.voxel_count());
  const Psf psf = make_psf(options, sp, ramp);
  const auto value_at = [radius, wall, cx, cy, z_lo, z_hi, psf,
                         polyps = out.polyps](const glm::dvec3& w) {
    const double rr = std::sqrt((w.x - cx) * (w.x - cx) + (w.y - cy) * (w.y - cy));
    const glm::dvec3 radial{w.x - cx, w.y - cy, 0.0};
    double value = kAirHu;
    value = blend(value, kPlasticHu, psf.cover(rr - (radius + wall), radial));
    // The lumen is the intersection of the cylinder and the slab between the caps; its distance's
    // gradient is that of whichever bound is active.
    const double side = rr - radius, below = z_lo - w.z, above = w.z - z_hi;
    const double lumen_sd = std::max({side, below, above});
    const glm::dvec3 lumen_grad = lumen_sd == side    ? radial
                                  : lumen_sd == below ? glm::dvec3{0.0, 0.0, -1.0}
                                                      : glm::dvec3{0.0, 0.0, 1.0};
    const double lumen = psf.cover(lumen_sd, lumen_grad);
    value = blend(value, kAirHu, lumen);
    for (const PhantomPolyp& p : polyps) {
      const double d = glm::length(w - p.centre_mm);
      if (d > p.radius_mm + psf.reach) continue;
      value = blend(value, p.hu, psf.cover(d - p.radius_mm, w - p.centre_mm) * lumen);
    }
    return value;
  };
  out.hu_at = value_at;
  const uint64_t seed_key = splitmix64(options.seed);
  const double sigma = options.noise_sigma_hu;
  const size_t rows = static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, rows, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t row = r.begin(); row != r.end(); ++row) {
          const int y = static_cast<int>(row % static_cast<size_t>(dims.y));
          const int z = static_cast<int>(row / static_cast<size_t>(dims.y));
          const double wy = y * sp.y, wz = z * sp.z;
          for (int x = 0; x < dims.x; ++x) {
            const double value = value_at(glm::dvec3{x * sp.x, wy, wz});
            const size_t idx = row * static_cast<size_t>(dims.x) + static_cast<size_t>(x);
            v.hu[idx] = to_hu(value + sigma * voxel_noise(seed_key, idx));
          }
        }
      });

  // The path stops a millimetre short of the caps, so every vertex is in open air.
  for (double z = z_lo + 1.0; z <= z_hi - 1.0 + 1e-9; z += 1.0)
    out.lumen_path_mm.push_back({cx, cy, z});

  out.camera.position = {cx, cy, z_lo + 0.15 * (z_hi - z_lo)};
  out.camera.look_at = {cx, cy, z_hi};
  out.camera.up = up_for(out.camera.look_at - out.camera.position);
  out.camera.fov_y_deg = 90.0;

  nlohmann::json polyps = nlohmann::json::array();
  for (const PhantomPolyp& p : out.polyps) {
    polyps.push_back(
        {{"centre_mm", to_json(p.centre_mm)}, {"radius_mm", p.radius_mm}, {"hu", p.hu}});
  }
  nlohmann::json path = nlohmann::json::array();
  for (const glm::dvec3& q : out.lumen_path_mm) path.push_back(to_json(q));
  out.sidecar = {
      {"phantom", "pipe"},
      {"seed", options.seed},
      {"dims", to_json(dims)},
      {"spacing_mm", to_json(sp)},
      {"origin_mm", to_json(v.origin_mm)},
      {"geometry_scale", g},
      {"noise_sigma_hu", sigma},
      {"partial_volume_ramp_mm", ramp},
      {"hu", {{"air", kAirHu}, {"plastic", kPlasticHu}, {"rubber", kRubberHu}}},
      {"pipe",
       {{"axis_mm", to_json(glm::dvec3{cx, cy, 0.0})},
        {"axis_direction", to_json(glm::dvec3{0.0, 0.0, 1.0})},
        {"inner_radius_mm", radius},
        {"wall_mm", wall},
        {"cap_mm", cap},
        {"lumen_z_mm", {z_lo, z_hi}}}},
      {"lumen_path_mm", path},
      {"polyps", polyps},
      {"camera", to_json(out.camera)},
  };
  // Only when on, so today's sidecars stay as they were.
  if (psf.band_limited) out.sidecar["scanner_psf_fwhm_mm"] = psf_json(psf);
  return out;
}

}  // namespace leapcast::prep::detail
