#include "leapcast/prep/phantom.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <glm/exponential.hpp>

#include "leapcast/io/memory_budget.hpp"
#include "phantom_detail.hpp"

namespace leapcast::prep {

namespace {

// The int16 volume, plus slack for the per-thread tiles and the model's tables.
constexpr double kPhantomBytesPerVoxel = 2.1;

}  // namespace

namespace detail {

void run_with_threads(int threads, const std::function<void()>& fn) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute(fn);
}

void store_hu(const std::vector<float>& grid, std::vector<int16_t>& hu) {
  hu.resize(grid.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.size(), 1 << 16),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) hu[i] = to_hu(grid[i]);
                    });
}

Psf make_psf(const PhantomOptions& options, const glm::dvec3& sp, double ramp_mm) {
  Psf psf;
  psf.ramp_mm = ramp_mm;
  psf.reach = ramp_mm;
  if (!options.scanner_psf_mm) return psf;
  // FWHM = 2 sqrt(2 ln 2) sigma.
  const double fwhm_per_sigma = 2.0 * std::sqrt(2.0 * std::log(2.0));
  double widest = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double fwhm = (*options.scanner_psf_mm)[a] > 0.0 ? (*options.scanner_psf_mm)[a] : sp[a];
    const double sigma = fwhm / fwhm_per_sigma;
    psf.var[a] = sigma * sigma;
    widest = std::max(widest, sigma);
  }
  psf.band_limited = true;
  psf.reach = 6.0 * widest;
  return psf;
}

nlohmann::json psf_json(const Psf& psf) {
  const double fwhm_per_sigma = 2.0 * std::sqrt(2.0 * std::log(2.0));
  return to_json(glm::sqrt(psf.var) * fwhm_per_sigma);
}

glm::dvec3 up_for(const glm::dvec3& forward) {
  const glm::dvec3 f = glm::normalize(forward);
  glm::dvec3 up{0.0, 1.0, 0.0};
  if (std::abs(glm::dot(f, up)) > 0.9) up = {0.0, 0.0, 1.0};
  return glm::normalize(up - glm::dot(up, f) * f);
}

nlohmann::json to_json(const glm::dvec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}
nlohmann::json to_json(const glm::ivec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}
nlohmann::json to_json(const Camera& c) {
  return {{"position_mm", to_json(c.position)},
          {"look_at_mm", to_json(c.look_at)},
          {"up", to_json(c.up)},
          {"fov_y_deg", c.fov_y_deg}};
}

}  // namespace detail

std::vector<std::string> phantom_kinds() {
  return {"pipe", "colon"};
}

glm::ivec3 default_phantom_dims(const std::string& kind) {
  if (kind == "pipe") return {512, 512, 107};
  if (kind == "colon") return {512, 512, 411};
  throw InputError("phantom: unknown kind '" + kind + "' (expected pipe or colon)");
}

glm::dvec3 phantom_spacing_mm(const std::string& kind) {
  if (kind == "pipe") return {0.5, 0.5, 1.0};
  if (kind == "colon") return {0.7, 0.7, 1.0};
  throw InputError("phantom: unknown kind '" + kind + "' (expected pipe or colon)");
}

Phantom make_phantom(const PhantomOptions& options) {
  glm::ivec3 dims = default_phantom_dims(options.kind);
  if (options.dims != glm::ivec3{0, 0, 0}) dims = options.dims;
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) {
    throw InputError("phantom: dimensions must be positive, got " + std::to_string(dims.x) + "x" +
                     std::to_string(dims.y) + "x" + std::to_string(dims.z));
  }
  if (!(options.noise_sigma_hu >= 0.0 && options.noise_sigma_hu <= 500.0)) {
    throw InputError("phantom: noise sigma must be in [0, 500] HU");
  }
  if (options.threads < 0) throw InputError("phantom: threads must be >= 0");
  if (options.scanner_psf_mm) {
    for (int a = 0; a < 3; ++a) {
      const double f = (*options.scanner_psf_mm)[a];
      if (!(f >= 0.0 && f <= 10.0)) {
        throw InputError(
            "phantom: scanner PSF FWHM must be in [0, 10] mm per axis (0: the "
            "axis's voxel spacing), got " +
            std::to_string(f));
      }
    }
  }
  io::check_memory(io::grid_bytes(dims, kPhantomBytesPerVoxel),
                   "phantom " + options.kind + " " + std::to_string(dims.x) + "x" +
                       std::to_string(dims.y) + "x" + std::to_string(dims.z));
  Phantom p;
  detail::run_with_threads(options.threads, [&] {
    p = options.kind == "pipe" ? detail::make_pipe(options, dims)
                               : detail::make_colon(options, dims);
  });
  return p;
}

}  // namespace leapcast::prep
