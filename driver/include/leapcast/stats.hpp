// What a frame reports besides its pixels.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace leapcast {

// The counts every backend keeps per ray, summed over a frame. One record for a task's, a
// thread's and a frame's counts alike, so partial counts are summed with += and land in
// FrameStats (its base) in one assignment.
struct RayCounts {
  uint64_t rays = 0;
  uint64_t iterations = 0;  // ray-loop iterations over all rays: each is one leap or one sample
                            // position
  uint64_t samples = 0;     // classified samples (LUT look-ups)
  uint64_t shaded = 0;      // samples that were non-transparent and went through gradient/shading
  uint64_t leaps = 0;
  uint64_t terminated_early = 0;
  uint64_t rays_hit = 0;  // rays that met a non-transparent sample

  // One finished ray.
  void add_ray(uint64_t ray_iterations, uint64_t ray_samples, uint64_t ray_shaded,
               uint64_t ray_leaps, bool terminated, bool hit) {
    ++rays;
    iterations += ray_iterations;
    samples += ray_samples;
    shaded += ray_shaded;
    leaps += ray_leaps;
    terminated_early += terminated ? 1 : 0;
    rays_hit += hit ? 1 : 0;
  }
  RayCounts& operator+=(const RayCounts& o) {
    rays += o.rays;
    iterations += o.iterations;
    samples += o.samples;
    shaded += o.shaded;
    leaps += o.leaps;
    terminated_early += o.terminated_early;
    rays_hit += o.rays_hit;
    return *this;
  }
  RayCounts& counts() { return *this; }
  const RayCounts& counts() const { return *this; }
  bool operator==(const RayCounts&) const = default;
};

struct FrameStats : RayCounts {
  std::string backend;
  std::string method;          // the leap mode actually used ("pure", "leap", "paper")
  std::string leap_status;     // LeapPlan::status: "valid", "fallback-pure", "rebuilt", ...
  std::string leap_note;       // LeapPlan::note: why a field was rejected, or its room to leap
  double leap_check_ms = 0.0;  // checking the field (once per field; 0 on later frames)
  double empty_vox_sum = 0.0;  // empty-space distance before the first non-transparent sample,
                               // in voxels (of the mean spacing), summed over rays that hit
  double ms = 0.0;             // wall-clock time of render()
  // Backend-specific counters, for example the accelerator's cycle and stall counts.
  std::map<std::string, double> counters;

  double mean_leaps_per_ray() const { return rays ? double(leaps) / double(rays) : 0.0; }
  double mean_empty_vox() const { return rays_hit ? empty_vox_sum / double(rays_hit) : 0.0; }
  double mean_iterations_per_ray() const { return rays ? double(iterations) / double(rays) : 0.0; }
};

// The median of per-frame figures (the mean of the middle two for an even count, 0 for none): what
// the benchmarks report, because single frames on a shared machine are noisy.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace leapcast
