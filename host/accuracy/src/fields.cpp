#include "leapcast/accuracy/fields.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

#include <glm/common.hpp>

namespace leapcast::accuracy {

namespace {

constexpr double kAir = Volume::kMinHu;

// Weights of the 4 samples at -1, 0, 1, 2 around a point at fraction t of the cell.
std::array<double, 4> catmull_rom_weights(double t) {
  const double t2 = t * t, t3 = t2 * t;
  return {0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t),
          0.5 * (t3 - t2)};
}

std::array<double, 4> bspline_weights(double t) {
  const double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
  return {u * u * u / 6.0, (3 * t3 - 6 * t2 + 4) / 6.0, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6.0,
          t3 / 6.0};
}

// A grid of doubles with the value outside it (air) and an origin offset in voxels: the cubic
// B-spline's coefficients live on the volume padded by `pad` voxels of air a side.
struct Grid {
  glm::ivec3 dims;
  int pad = 0;
  std::vector<float> v;
  double at(int x, int y, int z) const {
    x += pad, y += pad, z += pad;
    if (x < 0 || y < 0 || z < 0 || x >= dims.x || y >= dims.y || z >= dims.z) return kAir;
    return v[(size_t(z) * dims.y + y) * dims.x + x];
  }
};

// Unser's recursive prefilter (pole sqrt 3 - 2, gain 6) along one line, mirror boundaries.
void bspline_prefilter_line(std::vector<double>& c) {
  const double z = std::sqrt(3.0) - 2.0;
  const int n = int(c.size());
  for (double& x : c) x *= 6.0;
  double sum = c[0], zk = z;
  for (int k = 1; k < std::min(n, 40); ++k, zk *= z) sum += zk * c[k];
  c[0] = sum;
  for (int k = 1; k < n; ++k) c[k] += z * c[k - 1];
  c[n - 1] = (z / (z * z - 1.0)) * (c[n - 1] + z * c[n - 2]);
  for (int k = n - 2; k >= 0; --k) c[k] = z * (c[k + 1] - c[k]);
}

std::shared_ptr<const Grid> bspline_coefficients(const Volume& vol) {
  auto g = std::make_shared<Grid>();
  g->pad = 4;
  g->dims = vol.dims + glm::ivec3(2 * g->pad);
  const glm::ivec3 d = g->dims;
  g->v.assign(size_t(d.x) * d.y * d.z, float(kAir));
  for (int z = 0; z < vol.dims.z; ++z)
    for (int y = 0; y < vol.dims.y; ++y)
      for (int x = 0; x < vol.dims.x; ++x)
        g->v[(size_t(z + g->pad) * d.y + y + g->pad) * d.x + x + g->pad] = vol.at(x, y, z);
  const auto idx = [&](int x, int y, int z) { return (size_t(z) * d.y + y) * d.x + x; };
  std::vector<double> line;
  for (int axis = 0; axis < 3; ++axis) {
    const int n = d[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    line.resize(size_t(n));
    for (int q = 0; q < d[a2]; ++q)
      for (int p = 0; p < d[a1]; ++p) {
        glm::ivec3 c;
        c[a1] = p, c[a2] = q;
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          line[size_t(k)] = g->v[idx(c.x, c.y, c.z)];
        }
        bspline_prefilter_line(line);
        for (int k = 0; k < n; ++k) {
          c[axis] = k;
          g->v[idx(c.x, c.y, c.z)] = float(line[size_t(k)]);
        }
      }
  }
  return g;
}

template <typename Read>
double cubic(const Read& read, const glm::dvec3& ijk, std::array<double, 4> (*weights)(double)) {
  const glm::dvec3 f = glm::floor(ijk);
  const glm::ivec3 b(f);
  const std::array<double, 4> wx = weights(ijk.x - f.x), wy = weights(ijk.y - f.y),
                              wz = weights(ijk.z - f.z);
  double s = 0.0;
  for (int k = 0; k < 4; ++k) {
    double sy = 0.0;
    for (int j = 0; j < 4; ++j) {
      double sx = 0.0;
      for (int i = 0; i < 4; ++i) sx += wx[size_t(i)] * read(b.x + i - 1, b.y + j - 1, b.z + k - 1);
      sy += wy[size_t(j)] * sx;
    }
    s += wz[size_t(k)] * sy;
  }
  return s;
}

template <typename Read>
double trilinear(const Read& read, const glm::dvec3& ijk) {
  const glm::dvec3 f = glm::floor(ijk);
  const glm::ivec3 b(f);
  const glm::dvec3 t = ijk - f;
  double s = 0.0;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const double w = (i ? t.x : 1 - t.x) * (j ? t.y : 1 - t.y) * (k ? t.z : 1 - t.z);
        if (w != 0.0) s += w * read(b.x + i, b.y + j, b.z + k);
      }
  return s;
}

// The continuous object on a finer lattice, voxelised on demand in bricks.
class BrickCache {
 public:
  static constexpr int kB = 8;
  BrickCache(HuField hu, glm::dvec3 origin, glm::dvec3 spacing, glm::ivec3 dims)
      : hu_(std::move(hu)),
        origin_(origin),
        spacing_(spacing),
        dims_(dims),
        nb_((dims + glm::ivec3(kB - 1)) / kB),
        bricks_(size_t(nb_.x) * nb_.y * nb_.z) {}
  ~BrickCache() {
    for (auto& b : bricks_) delete[] b.load();
  }
  BrickCache(const BrickCache&) = delete;
  BrickCache& operator=(const BrickCache&) = delete;

  double at(int x, int y, int z) const {
    if (x < 0 || y < 0 || z < 0 || x >= dims_.x || y >= dims_.y || z >= dims_.z) return kAir;
    const glm::ivec3 b(x / kB, y / kB, z / kB);
    std::atomic<int16_t*>& slot = bricks_[(size_t(b.z) * nb_.y + b.y) * nb_.x + b.x];
    int16_t* p = slot.load(std::memory_order_acquire);
    if (!p) p = fill(slot, b);
    return p[((z % kB) * kB + y % kB) * kB + x % kB];
  }

 private:
  int16_t* fill(std::atomic<int16_t*>& slot, const glm::ivec3& b) const {
    auto* p = new int16_t[kB * kB * kB];
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const glm::dvec3 w = origin_ + glm::dvec3(b * kB + glm::ivec3(x, y, z)) * spacing_;
          const double v = std::clamp(std::round(hu_(w)), kAir, double(Volume::kMaxHu));
          p[(z * kB + y) * kB + x] = int16_t(v);
        }
    int16_t* expected = nullptr;
    if (slot.compare_exchange_strong(expected, p, std::memory_order_acq_rel)) return p;
    delete[] p;
    return expected;
  }

  HuField hu_;
  glm::dvec3 origin_, spacing_;
  glm::ivec3 dims_, nb_;
  mutable std::vector<std::atomic<int16_t*>> bricks_;
};

}  // namespace

HuField voxel_field(std::shared_ptr<const Volume> vol, Interpolant in) {
  const auto read = [v = vol.get()](int x, int y, int z) {
    return v->contains(x, y, z) ? double(v->at(x, y, z)) : kAir;
  };
  switch (in) {
    case Interpolant::kTrilinear:
      return [vol, read](const glm::dvec3& w) { return trilinear(read, vol->index_of_world(w)); };
    case Interpolant::kCatmullRom:
      return [vol, read](const glm::dvec3& w) {
        return cubic(read, vol->index_of_world(w), catmull_rom_weights);
      };
    case Interpolant::kBSpline: {
      std::shared_ptr<const Grid> c = bspline_coefficients(*vol);
      return [vol, c](const glm::dvec3& w) {
        const auto rc = [g = c.get()](int x, int y, int z) { return g->at(x, y, z); };
        return cubic(rc, vol->index_of_world(w), bspline_weights);
      };
    }
  }
  throw InputError("voxel_field: unknown interpolant");
}

GradientField central_gradient(HuField f, const glm::dvec3& sp) {
  return [f = std::move(f), sp](const glm::dvec3& w) {
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 e(0.0);
      e[a] = sp[a];
      g[a] = (f(w + e) - f(w - e)) / (2.0 * sp[a]);
    }
    return g;
  };
}

FineGrid fine_grid_field(HuField continuous, const Volume& grid, int factor) {
  if (factor < 1) throw InputError("fine grid: factor must be at least 1");
  // The lattice covers the support box (-1, n) of the coarse grid, so every sample a renderer
  // takes on the coarse grid reads fine voxels of the object, none of the air outside.
  const glm::dvec3 sp = grid.spacing_mm / double(factor);
  const glm::dvec3 origin = grid.origin_mm - grid.spacing_mm;
  const glm::ivec3 dims = (grid.dims + glm::ivec3(1)) * factor + glm::ivec3(1);
  auto cache = std::make_shared<BrickCache>(std::move(continuous), origin, sp, dims);
  HuField value = [c = cache.get(), origin, sp](const glm::dvec3& w) {
    const auto read = [c](int x, int y, int z) { return c->at(x, y, z); };
    return trilinear(read, (w - origin) / sp);
  };
  return {std::move(value), sp, cache};
}

}  // namespace leapcast::accuracy
