#include "leapcast/nav/centerline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "leapcast/nav/geodesic.hpp"
#include "leapcast/nav/grid.hpp"

namespace leapcast::nav {
namespace {

size_t flat(const glm::ivec3& dims, const glm::ivec3& v) {
  return (size_t(v.z) * size_t(dims.y) + size_t(v.y)) * size_t(dims.x) + size_t(v.x);
}

// The passable voxel nearest (in mm) to a world point.
glm::ivec3 snap(const DistanceField& ds, const GridView& g, const glm::dvec3& mm, double min_ds) {
  double best = INFINITY;
  glm::ivec3 out{-1};
  for (int z = 0; z < ds.dims.z; ++z)
    for (int y = 0; y < ds.dims.y; ++y)
      for (int x = 0; x < ds.dims.x; ++x) {
        const float d = ds.ds_mm[flat(ds.dims, {x, y, z})];
        if (d <= 0.0f || double(d) < min_ds) continue;
        const glm::dvec3 e = g.to_world(glm::dvec3(x, y, z)) - mm;
        const double dd = glm::dot(e, e);
        if (dd < best) {
          best = dd;
          out = {x, y, z};
        }
      }
  if (out.x < 0) throw InputError("centerline: no lumen voxel has the required clearance");
  return out;
}

// A point is acceptable when its trilinear Ds has the clearance and its nearest voxel is lumen (the
// two differ near the wall when slices are thick).
bool point_ok(const GridView& g, const glm::dvec3& p, double clearance) {
  if (g.sample(p) < clearance) return false;
  const glm::ivec3 v = g.nearest_voxel(p);
  return g.contains(v) && g.data[g.index(v.x, v.y, v.z)] > 0.0f;
}

// Every quarter of the smallest spacing along a segment is acceptable.
bool segment_ok(const GridView& g, const glm::dvec3& a, const glm::dvec3& b, double clearance) {
  const double q = 0.25 * std::min({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  const int n = std::max(1, int(std::ceil(glm::length(b - a) / q)));
  for (int k = 0; k <= n; ++k)
    if (!point_ok(g, a + (b - a) * (double(k) / n), clearance)) return false;
  return true;
}

// Moves p up the Ds gradient until it has the clearance (or gives up and returns the fallback).
glm::dvec3 lift(const GridView& g, glm::dvec3 p, double clearance, const glm::dvec3& fallback) {
  for (int it = 0; it < 32 && !point_ok(g, p, clearance); ++it) {
    const glm::dvec3 grad = g.gradient(p);
    const double len = glm::length(grad);
    if (len < 1e-9) break;
    p += (clearance - g.sample(p) + 0.05) * grad / (len * len);
  }
  return point_ok(g, p, clearance) ? p : fallback;
}

}  // namespace

double polyline_length(const std::vector<glm::dvec3>& pts) {
  double l = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) l += glm::length(pts[i] - pts[i - 1]);
  return l;
}

std::vector<glm::dvec3> resample_polyline(const std::vector<glm::dvec3>& pts, double step) {
  if (pts.size() < 2) return pts;
  const double total = polyline_length(pts);
  const int n = std::max(1, int(std::ceil(total / step)));
  const double h = total / n;
  std::vector<glm::dvec3> out;
  out.reserve(size_t(n) + 1);
  size_t seg = 0;
  double seg_start = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double s = std::min(total, i * h);
    while (seg + 2 < pts.size() && seg_start + glm::length(pts[seg + 1] - pts[seg]) < s) {
      seg_start += glm::length(pts[seg + 1] - pts[seg]);
      ++seg;
    }
    const double len = glm::length(pts[seg + 1] - pts[seg]);
    const double t = len > 0.0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
    out.push_back(pts[seg] + t * (pts[seg + 1] - pts[seg]));
  }
  return out;
}

Centerline extract_centerline(const DistanceField& ds, glm::dvec3 origin_mm,
                              const CenterlineOptions& o) {
  if (ds.ds_mm.size() != size_t(ds.dims.x) * size_t(ds.dims.y) * size_t(ds.dims.z) ||
      ds.ds_mm.empty()) {
    throw InputError("centerline: distance field buffer does not match its dims");
  }
  if (!(o.step_mm > 0.0) || !(o.min_clearance_mm >= 0.0)) {
    throw InputError("centerline: step must be positive and clearance non-negative");
  }
  const GridView g = view_of(ds, origin_mm);
  // The clearance is a trilinear Ds; a voxel passes when its own Ds exceeds it with a little room.
  const double need = o.min_clearance_mm;
  GeodesicOptions plain;
  plain.min_ds_mm = need;

  glm::ivec3 a, b;
  if (o.start_mm) {
    a = snap(ds, g, *o.start_mm, need);
  } else {
    const auto it = std::max_element(ds.ds_mm.begin(), ds.ds_mm.end());
    const glm::ivec3 seed = voxel_of_index(ds.dims, uint32_t(it - ds.ds_mm.begin()));
    if (double(*it) < need)
      throw InputError("centerline: no lumen voxel has the required clearance");
    a = voxel_of_index(ds.dims, geodesic(ds, {seed}, plain).farthest);
  }
  if (o.end_mm) {
    b = snap(ds, g, *o.end_mm, need);
  } else {
    b = voxel_of_index(ds.dims, geodesic(ds, {a}, plain).farthest);
  }

  GeodesicOptions pen = plain;
  pen.penalty_power = o.penalty_power;
  pen.eps_mm = o.eps_mm;
  pen.keep_parents = true;
  const GeodesicResult r = geodesic(ds, {a}, pen);
  if (r.dist[flat(ds.dims, b)] == kUnreached) {
    throw InputError("centerline: the endpoints are not connected through voxels with " +
                     std::to_string(need) + " mm clearance");
  }
  std::vector<glm::ivec3> vox = trace_parents(ds, r, b);
  std::reverse(vox.begin(), vox.end());

  Centerline c;
  c.start_voxel = a;
  c.end_voxel = b;
  c.raw_voxels = vox.size();
  std::vector<glm::dvec3> raw;
  raw.reserve(vox.size());
  for (const glm::ivec3& v : vox) raw.push_back(g.to_world(glm::dvec3(v)));

  // Constrained smoothing: a point moves toward its neighbours' mean only where it keeps the
  // clearance, so the guarantee holds after every pass.
  std::vector<glm::dvec3> pts = raw;
  const auto smooth = [&](std::vector<glm::dvec3>& p) {
    std::vector<glm::dvec3> next = p;
    for (int it = 0; it < o.smooth_iterations; ++it) {
      for (size_t i = 1; i + 1 < p.size(); ++i) {
        const glm::dvec3 q = p[i] + o.smooth_weight * (0.5 * (p[i - 1] + p[i + 1]) - p[i]);
        const bool ok = point_ok(g, q, need) && segment_ok(g, next[i - 1], q, need) &&
                        segment_ok(g, q, p[i + 1], need);
        next[i] = ok ? q : p[i];
      }
      p.swap(next);
      next = p;
    }
  };
  smooth(pts);
  pts = resample_polyline(pts, o.step_mm);
  smooth(pts);
  // Resampled points lie on chords between smoothed points; lift any that lost clearance.
  for (size_t i = 0; i < pts.size(); ++i) {
    if (point_ok(g, pts[i], need)) continue;
    size_t best = 0;
    double bd = INFINITY;
    for (size_t j = 0; j < raw.size(); ++j) {
      const double d = glm::length(raw[j] - pts[i]);
      if (d < bd) {
        bd = d;
        best = j;
      }
    }
    pts[i] = lift(g, pts[i], need, raw[best]);
  }
  // Chords that clip a wall voxel get a lifted midpoint until every segment is clear.
  for (int round = 0; round < 12; ++round) {
    std::vector<glm::dvec3> fixed{pts.front()};
    bool changed = false;
    for (size_t i = 1; i < pts.size(); ++i) {
      if (!segment_ok(g, pts[i - 1], pts[i], need)) {
        const glm::dvec3 m = 0.5 * (pts[i - 1] + pts[i]);
        size_t best = 0;
        for (size_t j = 1; j < raw.size(); ++j)
          if (glm::length(raw[j] - m) < glm::length(raw[best] - m)) best = j;
        fixed.push_back(lift(g, m, need, raw[best]));
        changed = true;
      }
      fixed.push_back(pts[i]);
    }
    pts.swap(fixed);
    if (!changed) break;
  }
  c.points_mm = pts;
  c.length_mm = polyline_length(pts);
  c.min_clearance_mm = INFINITY;
  for (const glm::dvec3& p : pts) {
    c.clearance_mm.push_back(g.sample(p));
    c.min_clearance_mm = std::min(c.min_clearance_mm, c.clearance_mm.back());
  }
  return c;
}

}  // namespace leapcast::nav
