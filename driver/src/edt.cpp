#include "leapcast/edt.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "leapcast/huge_pages.hpp"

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

// Row along x: squared distance to the nearest outside voxel of the same row, by a forward and
// a backward scan. dist is scratch of nx ints.
void row_x(const uint8_t* in, float* out, int nx, double sx, int* dist) {
  constexpr int kNone = std::numeric_limits<int>::max();
  int last = kNone;
  for (int x = 0; x < nx; ++x) {
    if (!in[x]) last = x;
    dist[x] = last == kNone ? kNone : x - last;
  }
  last = kNone;
  for (int x = nx - 1; x >= 0; --x) {
    if (!in[x]) last = x;
    if (last != kNone) dist[x] = std::min(dist[x], last - x);
  }
  for (int x = 0; x < nx; ++x) {
    out[x] = dist[x] == kNone ? kInf : static_cast<float>(dist[x] * sx * dist[x] * sx);
  }
}

struct ColumnScratch {
  explicit ColumnScratch(int n)
      : in(static_cast<size_t>(n) * kColumnGroup),
        out(static_cast<size_t>(n)),
        v(static_cast<size_t>(n)),
        z(static_cast<size_t>(n) + 1) {}
  std::vector<float> in, out;
  std::vector<int> v;
  std::vector<double> z;
};

// Envelopes `count` adjacent columns of n values each, the first at base, consecutive values
// `stride` floats apart: gathered into a contiguous buffer, transformed, scattered back. With
// finish set the scatter writes the final distance (the square root, inf as the largest float).
void columns(float* base, size_t stride, int n, int count, double w, bool finish,
             ColumnScratch& s) {
  const size_t len = static_cast<size_t>(n);
  // A column that is 0 everywhere (no inside voxel) stays 0; lumen masks are mostly such columns.
  bool any_inside = false;
  for (size_t i = 0; i < len; ++i) {
    const float* src = base + i * stride;
    for (int b = 0; b < count; ++b) {
      s.in[static_cast<size_t>(b) * len + i] = src[b];
      any_inside |= src[b] != 0.0f;
    }
  }
  if (!any_inside) return;
  for (int b = 0; b < count; ++b) {
    float* line = s.in.data() + static_cast<size_t>(b) * len;
    if (std::all_of(line, line + n, [](float f) { return f == 0.0f; })) continue;
    lower_envelope(line, s.out.data(), n, w, s.v.data(), s.z.data());
    std::copy(s.out.begin(), s.out.end(), line);
  }
  constexpr float kLargest = std::numeric_limits<float>::max();
  for (size_t i = 0; i < len; ++i) {
    float* dst = base + i * stride;
    for (int b = 0; b < count; ++b) {
      const float q = s.in[static_cast<size_t>(b) * len + i];
      dst[b] = !finish ? q : (q < kInf ? std::sqrt(q) : kLargest);
    }
  }
}

// Passes x and y slice by slice, so that each slice is transformed while it sits in cache.
void pass_xy(const std::vector<uint8_t>& inside, std::vector<float>& sq, glm::ivec3 dims,
             glm::dvec3 sp, ProgressReporter& progress) {
  const size_t nx = static_cast<size_t>(dims.x), slice = nx * static_cast<size_t>(dims.y);
  tbb::parallel_for(tbb::blocked_range<int>(0, dims.z, 1), [&](const tbb::blocked_range<int>& r) {
    std::vector<int> dist(nx);
    ColumnScratch scratch(dims.y);
    for (int z = r.begin(); z != r.end(); ++z) {
      float* plane = sq.data() + static_cast<size_t>(z) * slice;
      const uint8_t* mask = inside.data() + static_cast<size_t>(z) * slice;
      for (int y = 0; y < dims.y; ++y) {
        row_x(mask + static_cast<size_t>(y) * nx, plane + static_cast<size_t>(y) * nx, dims.x, sp.x,
              dist.data());
      }
      for (int x0 = 0; x0 < dims.x; x0 += kColumnGroup) {
        columns(plane + x0, nx, dims.y, std::min(kColumnGroup, dims.x - x0), sp.y * sp.y, false,
                scratch);
      }
      progress.add(static_cast<size_t>(dims.y) + nx);
    }
  });
}

// Pass z, finishing every distance.
void pass_z(std::vector<float>& sq, glm::ivec3 dims, double sz, ProgressReporter& progress) {
  const size_t nx = static_cast<size_t>(dims.x), slice = nx * static_cast<size_t>(dims.y);
  const int groups = (dims.x + kColumnGroup - 1) / kColumnGroup;
  const size_t tasks = static_cast<size_t>(dims.y) * static_cast<size_t>(groups);
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tasks, 4), [&](const tbb::blocked_range<size_t>& r) {
        ColumnScratch scratch(dims.z);
        size_t lines = 0;
        for (size_t task = r.begin(); task != r.end(); ++task) {
          const size_t y = task / static_cast<size_t>(groups);
          const int x0 = static_cast<int>(task % static_cast<size_t>(groups)) * kColumnGroup;
          const int count = std::min(kColumnGroup, dims.x - x0);
          columns(sq.data() + y * nx + static_cast<size_t>(x0), slice, dims.z, count, sz * sz, true,
                  scratch);
          lines += static_cast<size_t>(count);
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

  std::vector<float> result = zeroed<float>(count);
  pass_xy(inside, result, dims, spacing_mm, reporter);
  pass_z(result, dims, spacing_mm.z, reporter);
  reporter.finish();
  return result;
}

DistanceField transparent_space_field(const Volume& volume, int max_transparent_hu) {
  volume.validate("transparent-space field");
  const size_t count = volume.voxel_count();
  std::vector<uint8_t> inside = zeroed<uint8_t>(count);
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
