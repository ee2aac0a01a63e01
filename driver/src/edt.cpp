#include "leapcast/edt.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace leapcast {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Columns of the y and z passes are processed in groups of adjacent x so that every gather and
// scatter touches whole cache lines instead of one float per line.
constexpr int kColumnGroup = 16;

// Reports progress from the calling thread only, and only when the fraction has moved by at
// least 1%, so callers need no locking and see few calls.
class ProgressReporter {
 public:
  ProgressReporter(const ProgressFn& fn, size_t total_units)
      : fn_(fn), total_(total_units), owner_(std::this_thread::get_id()) {}

  void add(size_t units) {
    const size_t done = done_.fetch_add(units, std::memory_order_relaxed) + units;
    if (!fn_ || std::this_thread::get_id() != owner_) return;
    const double fraction = static_cast<double>(done) / static_cast<double>(total_);
    if (fraction - last_ >= 0.01) {
      last_ = fraction;
      fn_(std::min(fraction, 1.0));
    }
  }
  void finish() {
    if (fn_) fn_(1.0);
  }

 private:
  const ProgressFn& fn_;
  size_t total_;
  std::thread::id owner_;
  std::atomic<size_t> done_{0};
  double last_ = 0.0;
};

// Lower envelope of the parabolas w*(q - p)^2 + f[p] over the sites p with finite f, written to d
// (Felzenszwalb & Huttenlocher 2012, with the grid weight w = spacing^2 of this axis). v and z
// are scratch of size n and n + 1. Sites with f = inf (no outside voxel found on earlier axes)
// contribute nothing; if there is none at all, d stays inf.
void lower_envelope(const float* f, float* d, int n, double w, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kInf)) continue;
    const double fq = static_cast<double>(f[q]) + w * q * q;
    double s = -std::numeric_limits<double>::infinity();
    while (k >= 0) {
      const int p = v[k];
      s = (fq - (static_cast<double>(f[p]) + w * p * p)) / (2.0 * w * (q - p));
      if (s <= z[k]) {
        --k;
      } else {
        break;
      }
    }
    if (k < 0) s = -std::numeric_limits<double>::infinity();
    ++k;
    v[k] = q;
    z[k] = s;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  z[k + 1] = std::numeric_limits<double>::infinity();
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q] = static_cast<float>(w * dq * dq + static_cast<double>(f[v[j]]));
  }
}

// Pass along x: squared distance to the nearest outside voxel of the same row, by a forward and
// a backward scan.
void pass_x(const std::vector<uint8_t>& inside, std::vector<float>& sq, glm::ivec3 dims, double sx,
            ProgressReporter& progress) {
  const int nx = dims.x;
  const size_t rows = static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, rows, 64), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<int> dist(static_cast<size_t>(nx));
        for (size_t row = r.begin(); row != r.end(); ++row) {
          const uint8_t* in = inside.data() + row * static_cast<size_t>(nx);
          float* out = sq.data() + row * static_cast<size_t>(nx);
          constexpr int kNone = std::numeric_limits<int>::max();
          int last = kNone;
          for (int x = 0; x < nx; ++x) {
            if (!in[x]) last = x;
            dist[static_cast<size_t>(x)] = last == kNone ? kNone : x - last;
          }
          last = kNone;
          for (int x = nx - 1; x >= 0; --x) {
            if (!in[x]) last = x;
            if (last != kNone)
              dist[static_cast<size_t>(x)] = std::min(dist[static_cast<size_t>(x)], last - x);
          }
          for (int x = 0; x < nx; ++x) {
            const int dx = dist[static_cast<size_t>(x)];
            out[x] = dx == kNone ? kInf : static_cast<float>(dx * sx * dx * sx);
          }
        }
        progress.add(r.size());
      });
}

// Pass along y (axis 1) or z (axis 2), in place on sq. Lines are grouped kColumnGroup adjacent x
// at a time; each group is gathered into a contiguous buffer, enveloped, and scattered back.
void pass_yz(std::vector<float>& sq, glm::ivec3 dims, int axis, double spacing,
             ProgressReporter& progress) {
  const int nx = dims.x;
  const int n = axis == 1 ? dims.y : dims.z;
  const int other = axis == 1 ? dims.z : dims.y;
  const size_t stride =
      axis == 1 ? static_cast<size_t>(nx) : static_cast<size_t>(nx) * static_cast<size_t>(dims.y);
  const int groups_per_plane = (nx + kColumnGroup - 1) / kColumnGroup;
  const size_t tasks = static_cast<size_t>(other) * static_cast<size_t>(groups_per_plane);
  const double w = spacing * spacing;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tasks, 4), [&](const tbb::blocked_range<size_t>& r) {
        const size_t len = static_cast<size_t>(n);
        std::vector<float> in(len * kColumnGroup);
        std::vector<float> out(len);
        std::vector<int> v(len);
        std::vector<double> z(len + 1);
        size_t lines = 0;
        for (size_t task = r.begin(); task != r.end(); ++task) {
          const int o = static_cast<int>(task / static_cast<size_t>(groups_per_plane));
          const int x0 =
              static_cast<int>(task % static_cast<size_t>(groups_per_plane)) * kColumnGroup;
          const int count = std::min(kColumnGroup, nx - x0);
          // First voxel of the group: (x0, o, 0) for the z pass, (x0, 0, o) for the y pass.
          const size_t base = axis == 1 ? static_cast<size_t>(o) * static_cast<size_t>(nx) *
                                                  static_cast<size_t>(dims.y) +
                                              x0
                                        : static_cast<size_t>(o) * static_cast<size_t>(nx) + x0;
          // A line that is 0 everywhere (no inside voxel) stays 0; lumen masks are mostly such
          // lines.
          bool any_inside = false;
          for (size_t i = 0; i < len; ++i) {
            const float* src = sq.data() + base + i * stride;
            for (int b = 0; b < count; ++b) {
              in[static_cast<size_t>(b) * len + i] = src[b];
              any_inside |= src[b] != 0.0f;
            }
          }
          lines += static_cast<size_t>(count);
          if (!any_inside) continue;
          for (int b = 0; b < count; ++b) {
            float* line = in.data() + static_cast<size_t>(b) * len;
            if (std::all_of(line, line + n, [](float f) { return f == 0.0f; })) continue;
            lower_envelope(line, out.data(), n, w, v.data(), z.data());
            std::copy(out.begin(), out.end(), line);
          }
          for (size_t i = 0; i < len; ++i) {
            float* dst = sq.data() + base + i * stride;
            for (int b = 0; b < count; ++b) dst[b] = in[static_cast<size_t>(b) * len + i];
          }
        }
        progress.add(lines);
      });
}

}  // namespace

std::vector<float> euclidean_distance_mm(const std::vector<uint8_t>& inside, glm::ivec3 dims,
                                         glm::dvec3 spacing_mm, const ProgressFn& progress) {
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) {
    throw InputError("distance transform: dimensions must be positive, got " +
                     std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                     std::to_string(dims.z));
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(spacing_mm[a]) || spacing_mm[a] <= 0.0) {
      throw InputError("distance transform: spacing must be finite and positive on axis " +
                       std::to_string(a));
    }
  }
  const size_t count =
      static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  if (inside.size() != count) {
    throw InputError("distance transform: mask has " + std::to_string(inside.size()) +
                     " voxels, dimensions need " + std::to_string(count));
  }

  const size_t lines_x = static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  const size_t lines_y = static_cast<size_t>(dims.x) * static_cast<size_t>(dims.z);
  const size_t lines_z = static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y);
  ProgressReporter reporter(progress, lines_x + lines_y + lines_z);

  std::vector<float> result(count);
  pass_x(inside, result, dims, spacing_mm.x, reporter);
  pass_yz(result, dims, 1, spacing_mm.y, reporter);
  pass_yz(result, dims, 2, spacing_mm.z, reporter);

  constexpr float kLargest = std::numeric_limits<float>::max();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 16),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        const float s = result[i];
                        result[i] = s < kInf ? std::sqrt(s) : kLargest;
                      }
                    });
  reporter.finish();
  return result;
}

DistanceField transparent_space_field(const Volume& volume, int max_transparent_hu) {
  volume.validate("transparent-space field");
  const size_t count = volume.voxel_count();
  std::vector<uint8_t> inside(count);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, count, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          // Compare what the renderer sees: the value clamped to the 12-bit range.
          const int hu = std::clamp(static_cast<int>(volume.hu[i]), Volume::kMinHu, Volume::kMaxHu);
          inside[i] = hu <= max_transparent_hu ? 1 : 0;
        }
      });
  DistanceField field;
  field.dims = volume.dims;
  field.spacing_mm = volume.spacing_mm;
  field.ds_mm = euclidean_distance_mm(inside, volume.dims, volume.spacing_mm);
  field.lumen_max_hu = max_transparent_hu;
  field.lumen_threshold_hu = max_transparent_hu + 1;
  field.kind = "transparent";
  return field;
}

}  // namespace leapcast
