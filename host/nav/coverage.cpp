#include "leapcast/nav/coverage.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "leapcast/nav/geodesic.hpp"

namespace leapcast::nav {
namespace {

size_t flat(const glm::ivec3& d, const glm::ivec3& v) {
  return (size_t(v.z) * size_t(d.y) + size_t(v.y)) * size_t(d.x) + size_t(v.x);
}
bool inside(const glm::ivec3& d, const glm::ivec3& v) {
  return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < d.x && v.y < d.y && v.z < d.z;
}

}  // namespace

WallCoverage::WallCoverage(std::shared_ptr<const DistanceField> ds, glm::dvec3 origin_mm)
    : ds_(std::move(ds)), origin_(origin_mm) {
  if (!ds_ || ds_->ds_mm.size() != size_t(ds_->dims.x) * ds_->dims.y * ds_->dims.z) {
    throw InputError("coverage: distance field missing or its buffer does not match its dims");
  }
  const glm::ivec3 d = ds_->dims;
  wall_.assign(ds_->ds_mm.size(), 0);
  seen_.assign(ds_->ds_mm.size(), 0);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        const size_t i = flat(d, {x, y, z});
        if (ds_->ds_mm[i] > 0.0f) continue;
        uint8_t bits = 0;
        for (int a = 0; a < 3; ++a) {
          for (int s = 0; s < 2; ++s) {
            glm::ivec3 n(x, y, z);
            n[a] += s ? 1 : -1;
            if (inside(d, n) && ds_->ds_mm[flat(d, n)] > 0.0f) bits |= uint8_t(1u << (2 * a + s));
          }
        }
        wall_[i] = bits;
        for (int b = 0; b < 6; ++b)
          if (bits & (1u << b)) total_area_ += face_area(b);
      }
}

double WallCoverage::face_area(int bit) const {
  const int a = bit / 2;
  return ds_->spacing_mm[(a + 1) % 3] * ds_->spacing_mm[(a + 2) % 3];
}

void WallCoverage::clear_seen() {
  std::fill(seen_.begin(), seen_.end(), 0);
}

double WallCoverage::seen_area_mm2() const {
  double a = 0.0;
  for (size_t i = 0; i < seen_.size(); ++i) {
    if (!seen_[i]) continue;
    for (int b = 0; b < 6; ++b)
      if (seen_[i] & (1u << b)) a += face_area(b);
  }
  return a;
}

RayHit WallCoverage::cast(const glm::dvec3& from_mm, const glm::dvec3& dir_in) const {
  RayHit h;
  const glm::ivec3 dims = ds_->dims;
  const glm::dvec3 sp = ds_->spacing_mm;
  const double diag = glm::length(sp);
  const glm::dvec3 dir = glm::normalize(dir_in);
  const glm::dvec3 q0 = (from_mm - origin_) / sp;
  const glm::dvec3 di = dir / sp;  // index units per mm
  const double t_max = glm::length(glm::dvec3(dims) * sp) + diag;
  const double leap_min = 2.0 * diag;
  const auto ds_at = [&](const glm::ivec3& v) { return double(ds_->ds_mm[flat(dims, v)]); };

  double t = 0.0;
  glm::ivec3 cell = glm::ivec3(glm::floor(q0 + 0.5));
  if (!inside(dims, cell) || ds_at(cell) <= 0.0) return h;
  while (t < t_max) {
    const glm::dvec3 q = q0 + t * di;
    cell = glm::ivec3(glm::floor(q + 0.5));
    if (!inside(dims, cell)) return h;
    const double d = ds_at(cell);
    if (d > leap_min) {
      // Every wall cell lies at least Ds - |p - centre| - half a diagonal >= Ds - diag away.
      t += d - diag;
      continue;
    }
    glm::ivec3 step;
    glm::dvec3 t_next, t_delta;
    for (int a = 0; a < 3; ++a) {
      if (di[a] > 0) {
        step[a] = 1;
        t_next[a] = t + (cell[a] + 0.5 - q[a]) / di[a];
        t_delta[a] = 1.0 / di[a];
      } else if (di[a] < 0) {
        step[a] = -1;
        t_next[a] = t + (cell[a] - 0.5 - q[a]) / di[a];
        t_delta[a] = -1.0 / di[a];
      } else {
        step[a] = 0;
        t_next[a] = INFINITY;
        t_delta[a] = INFINITY;
      }
    }
    bool leap_again = false;
    while (!leap_again) {
      const int a =
          t_next.x < t_next.y ? (t_next.x < t_next.z ? 0 : 2) : (t_next.y < t_next.z ? 1 : 2);
      t = t_next[a];
      if (t > t_max) return h;
      cell[a] += step[a];
      t_next[a] += t_delta[a];
      if (!inside(dims, cell)) return h;
      const double dn = ds_at(cell);
      if (dn <= 0.0) {
        h.hit = true;
        h.voxel = cell;
        h.face_bit = 2 * a + (step[a] > 0 ? 0 : 1);
        h.t_mm = t;
        return h;
      }
      if (dn > 2.0 * leap_min) leap_again = true;
    }
  }
  return h;
}

size_t WallCoverage::add_view(const Camera& camera, int width, int height) {
  if (width < 1 || height < 1) throw InputError("coverage: image size must be positive");
  camera.validate();
  const CameraBasis b = camera_basis(camera);
  const double aspect = double(width) / double(height);
  std::atomic<size_t> fresh{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
    size_t local = 0;
    for (int py = r.begin(); py < r.end(); ++py) {
      for (int px = 0; px < width; ++px) {
        const double sx = (2.0 * (px + 0.5) / width - 1.0) * b.tan_half_fov * aspect;
        const double sy = (1.0 - 2.0 * (py + 0.5) / height) * b.tan_half_fov;
        const RayHit hit = cast(camera.position, b.forward + sx * b.right + sy * b.up);
        if (!hit.hit) continue;
        const size_t i = flat(ds_->dims, hit.voxel);
        const uint8_t bit = uint8_t(1u << hit.face_bit);
        if (!(wall_[i] & bit)) continue;
        const uint8_t before = std::atomic_ref<uint8_t>(seen_[i]).fetch_or(bit);
        if (!(before & bit)) ++local;
      }
    }
    fresh += local;
  });
  return fresh.load();
}

std::vector<MissedRegion> WallCoverage::missed_regions(const std::vector<Camera>& path,
                                                       double min_area_mm2,
                                                       size_t max_regions) const {
  const glm::ivec3 dims = ds_->dims;
  const glm::dvec3 sp = ds_->spacing_mm;
  std::vector<uint8_t> visited(wall_.size(), 0);
  std::vector<MissedRegion> out;
  struct Face {
    glm::ivec3 v;
    int bit;
  };
  std::vector<std::vector<Face>> region_faces;
  for (size_t start = 0; start < wall_.size(); ++start) {
    if (visited[start] || !(wall_[start] & ~seen_[start])) continue;
    MissedRegion r;
    std::vector<Face> faces;
    std::deque<glm::ivec3> queue{voxel_of_index(dims, uint32_t(start))};
    visited[start] = 1;
    r.bbox_min = r.bbox_max = queue.front();
    while (!queue.empty()) {
      const glm::ivec3 v = queue.front();
      queue.pop_front();
      const size_t i = flat(dims, v);
      const uint8_t miss = uint8_t(wall_[i] & ~seen_[i]);
      for (int b = 0; b < 6; ++b) {
        if (!(miss & (1u << b))) continue;
        glm::dvec3 c = origin_ + glm::dvec3(v) * sp;
        c[b / 2] += (b & 1 ? 0.5 : -0.5) * sp[b / 2];
        const double a = face_area(b);
        r.area_mm2 += a;
        r.centroid_mm += a * c;
        ++r.faces;
        faces.push_back({v, b});
      }
      r.bbox_min = glm::min(r.bbox_min, v);
      r.bbox_max = glm::max(r.bbox_max, v);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const glm::ivec3 n = v + glm::ivec3(dx, dy, dz);
            if (!inside(dims, n)) continue;
            const size_t j = flat(dims, n);
            if (visited[j] || !(wall_[j] & ~seen_[j])) continue;
            visited[j] = 1;
            queue.push_back(n);
          }
    }
    r.centroid_mm /= r.area_mm2;
    if (r.area_mm2 >= min_area_mm2) {
      out.push_back(r);
      region_faces.push_back(std::move(faces));
    }
  }
  std::vector<size_t> order(out.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return out[a].area_mm2 > out[b].area_mm2; });
  if (order.size() > max_regions) order.resize(max_regions);

  std::vector<MissedRegion> sorted;
  for (size_t k : order) {
    MissedRegion r = out[k];
    // The face nearest the centroid stands for the region.
    const Face* rep = nullptr;
    glm::dvec3 rep_c(0.0);
    double best = INFINITY;
    for (const Face& f : region_faces[k]) {
      glm::dvec3 c = origin_ + glm::dvec3(f.v) * sp;
      c[f.bit / 2] += (f.bit & 1 ? 0.5 : -0.5) * sp[f.bit / 2];
      const double d = glm::length(c - r.centroid_mm);
      if (d < best) {
        best = d;
        rep = &f;
        rep_c = c;
      }
    }
    glm::dvec3 normal(0.0);  // into the lumen
    normal[rep->bit / 2] = rep->bit & 1 ? 1.0 : -1.0;
    double nearest = INFINITY;
    for (size_t fi = 0; fi < path.size(); ++fi) {
      const glm::dvec3 to = rep_c - path[fi].position;
      const double dist = glm::length(to);
      if (dist <= 0.0 || dist >= nearest || glm::dot(normal, -to) <= 0.0) continue;
      const RayHit h = cast(path[fi].position, to);
      if (h.hit && h.voxel == rep->v && h.face_bit == rep->bit) {
        nearest = dist;
        r.frame = int(fi);
        r.look_dir = to / dist;
        r.distance_mm = dist;
      }
    }
    sorted.push_back(r);
  }
  return sorted;
}

Image WallCoverage::overview(int axis, double opacity) const {
  if (axis < 0 || axis > 2) throw InputError("coverage: overview axis must be 0, 1 or 2");
  const glm::ivec3 dims = ds_->dims;
  const glm::dvec3 sp = ds_->spacing_mm;
  const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;  // image x, image y (up)
  const double px = std::min(sp[u], sp[v]);
  const int w = std::max(1, int(std::lround(dims[u] * sp[u] / px)));
  const int h = std::max(1, int(std::lround(dims[v] * sp[v] / px)));
  Image img(w, h);
  tbb::parallel_for(0, h, [&](int iy) {
    for (int ix = 0; ix < w; ++ix) {
      glm::ivec3 c(0);
      c[u] = std::min(dims[u] - 1, int((ix + 0.5) * px / sp[u]));
      c[v] = std::min(dims[v] - 1, int((h - 1 - iy + 0.5) * px / sp[v]));
      double r = 0, g = 0, bl = 0, a = 0;
      for (int k = 0; k < dims[axis] && a < 0.995; ++k) {
        c[axis] = k;
        const size_t i = flat(dims, c);
        if (!wall_[i]) continue;
        const bool missed = (wall_[i] & ~seen_[i]) != 0;
        const double al = missed ? std::min(1.0, 4.0 * opacity) : opacity;
        const double cr = missed ? 1.0 : 0.85, cg = missed ? 0.1 : 0.85, cb = missed ? 0.1 : 0.9;
        const double wgt = (1.0 - a) * al;
        r += wgt * cr;
        g += wgt * cg;
        bl += wgt * cb;
        a += wgt;
      }
      uint8_t* p = img.pixel(ix, iy);
      p[0] = uint8_t(std::lround(255.0 * std::min(1.0, r)));
      p[1] = uint8_t(std::lround(255.0 * std::min(1.0, g)));
      p[2] = uint8_t(std::lround(255.0 * std::min(1.0, bl)));
      p[3] = uint8_t(std::lround(255.0 * std::min(1.0, a)));
    }
  });
  return img;
}

}  // namespace leapcast::nav
