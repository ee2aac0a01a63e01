#include <algorithm>
#include <cmath>
#include <deque>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "leapcast/prep/prep.hpp"

namespace leapcast::prep {

namespace {

struct Peak {
  float ds = -1.0f;
  size_t index = 0;
};

Peak largest_ds(const std::vector<float>& ds) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, ds.size(), 1 << 16), Peak{},
      [&](const tbb::blocked_range<size_t>& r, Peak p) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          if (ds[i] > p.ds) p = {ds[i], i};
        }
        return p;
      },
      [](const Peak& a, const Peak& b) {
        if (a.ds != b.ds) return a.ds > b.ds ? a : b;
        return a.index < b.index ? a : b;
      });
}

// Eigenvector of the largest eigenvalue of a symmetric 3x3 matrix, by cyclic Jacobi rotations;
// its sign is fixed so that its largest component is positive.
glm::dvec3 principal_axis(double a[3][3]) {
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-24 * diag) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {
          const double kp = a[k][p], kq = a[k][q];
          a[k][p] = c * kp - s * kq;
          a[k][q] = s * kp + c * kq;
        }
        for (int k = 0; k < 3; ++k) {
          const double pk = a[p][k], qk = a[q][k];
          a[p][k] = c * pk - s * qk;
          a[q][k] = s * pk + c * qk;
        }
        for (int k = 0; k < 3; ++k) {
          const double kp = v[k][p], kq = v[k][q];
          v[k][p] = c * kp - s * kq;
          v[k][q] = s * kp + c * kq;
        }
      }
  }
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (a[k][k] > a[best][best]) best = k;
  }
  glm::dvec3 axis{v[0][best], v[1][best], v[2][best]};
  int big = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(axis[k]) > std::abs(axis[big])) big = k;
  }
  if (axis[big] < 0.0) axis = -axis;
  return glm::normalize(axis);
}

glm::dvec3 up_for(const glm::dvec3& forward) {
  glm::dvec3 up{0.0, 1.0, 0.0};
  if (std::abs(glm::dot(forward, up)) > 0.9) up = {0.0, 0.0, 1.0};
  return glm::normalize(up - glm::dot(up, forward) * forward);
}

}  // namespace

Camera suggest_camera(const DistanceField& field, glm::dvec3 origin_mm) {
  const glm::ivec3 d = field.dims;
  const size_t count = static_cast<size_t>(std::max(d.x, 0)) *
                       static_cast<size_t>(std::max(d.y, 0)) *
                       static_cast<size_t>(std::max(d.z, 0));
  if (count == 0 || field.ds_mm.size() != count) {
    throw InputError("camera: the distance field's size does not match its dimensions");
  }
  const glm::dvec3 sp = field.spacing_mm;
  const auto world = [&](glm::ivec3 v) { return origin_mm + glm::dvec3(v) * sp; };
  const auto index = [&](glm::ivec3 v) {
    return (static_cast<size_t>(v.z) * static_cast<size_t>(d.y) + static_cast<size_t>(v.y)) *
               static_cast<size_t>(d.x) +
           static_cast<size_t>(v.x);
  };
  const Peak peak = largest_ds(field.ds_mm);
  if (!(peak.ds > 0.0f)) throw InputError("camera: the distance field has no lumen voxel");
  const glm::ivec3 p0{
      static_cast<int>(peak.index % static_cast<size_t>(d.x)),
      static_cast<int>((peak.index / static_cast<size_t>(d.x)) % static_cast<size_t>(d.y)),
      static_cast<int>(peak.index / (static_cast<size_t>(d.x) * static_cast<size_t>(d.y)))};
  const double max_sp = std::max({sp.x, sp.y, sp.z});
  // With no wall anywhere Ds is "infinite"; a grid-sized radius stands in for it.
  const glm::dvec3 extent = glm::dvec3(d) * sp;
  const double ds0 =
      std::min(static_cast<double>(peak.ds), 0.5 * std::min({extent.x, extent.y, extent.z}));
  const double core_ds = 0.5 * ds0;
  const double rho = std::clamp(3.0 * ds0, 10.0 * max_sp, 80.0);

  // The core around p0, flood-filled inside a box that holds the ball of radius rho.
  const glm::ivec3 reach = glm::ivec3(glm::ceil(glm::dvec3(rho) / sp));
  const glm::ivec3 lo = glm::max(p0 - reach, glm::ivec3(0));
  const glm::ivec3 hi = glm::min(p0 + reach, d - 1);
  const glm::ivec3 box = hi - lo + 1;
  std::vector<uint8_t> seen(static_cast<size_t>(box.x) * box.y * box.z, 0);
  const auto local = [&](glm::ivec3 v) {
    const glm::ivec3 q = v - lo;
    return (static_cast<size_t>(q.z) * box.y + q.y) * box.x + q.x;
  };
  std::deque<glm::ivec3> queue{p0};
  seen[local(p0)] = 1;
  double n = 0.0;
  glm::dvec3 sum{0.0};
  double m[3][3] = {};
  const glm::dvec3 w0 = world(p0);
  static constexpr glm::ivec3 kSteps[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                           {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  while (!queue.empty()) {
    const glm::ivec3 v = queue.front();
    queue.pop_front();
    const glm::dvec3 r = world(v) - w0;
    n += 1.0;
    sum += r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] += r[i] * r[j];
    for (const glm::ivec3& s : kSteps) {
      const glm::ivec3 u = v + s;
      if (glm::any(glm::lessThan(u, lo)) || glm::any(glm::greaterThan(u, hi))) continue;
      if (seen[local(u)]) continue;
      seen[local(u)] = 1;
      if (field.ds_mm[index(u)] < core_ds || glm::length(world(u) - w0) > rho) continue;
      queue.push_back(u);
    }
  }
  const glm::dvec3 mean = sum / n;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = m[i][j] / n - mean[i] * mean[j];
  glm::dvec3 axis{0.0, 0.0, 1.0};
  if (n >= 8.0) axis = principal_axis(m);

  // Walk both ways along the axis while the lumen stays open.
  const double step = 0.5 * std::min({sp.x, sp.y, sp.z});
  const double limit = 4.0 * rho;
  struct Walk {
    double length = 0.0;
    bool left_grid = false;
  };
  const auto walk = [&](double sign) {
    Walk w;
    while (w.length + step <= limit) {
      const glm::dvec3 q = w0 + (sign * (w.length + step)) * axis;
      const glm::ivec3 v = glm::ivec3(glm::round((q - origin_mm) / sp));
      if (glm::any(glm::lessThan(v, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(v, d))) {
        w.left_grid = true;
        break;
      }
      if (field.ds_mm[index(v)] < core_ds) break;
      w.length += step;
    }
    return w;
  };
  const Walk ahead = walk(1.0), behind = walk(-1.0);
  // A lumen that is open at the edge of the scan (the trachea at the top slice) is entered from
  // there; otherwise the camera backs up along the longer walk.
  double back = behind.length >= ahead.length ? -1.0 : 1.0;
  if (ahead.left_grid != behind.left_grid) back = ahead.left_grid ? 1.0 : -1.0;
  const double distance = back > 0 ? ahead.length : behind.length;
  Camera c;
  c.position = w0 + (back * distance) * axis;
  const glm::dvec3 forward = -back * axis;
  c.look_at = c.position + std::max(ds0, 1.0) * forward;
  c.up = up_for(forward);
  c.fov_y_deg = 90.0;
  return c;
}

}  // namespace leapcast::prep
