// Electronic cleansing as three materials: air (the lumen), tissue (the wall) and tagged fluid,
// with the fluid below a horizontal level. Gravity and each pool's level are read from the voxels
// between air and fluid; then a voxel near the fluid holds, by its height, a known mixture of air
// and fluid in its lumen part, so its one HU value gives its tissue fraction, and the cleansed
// voxel is that tissue fraction against air. Only the three materials' values are assumed (the
// fluid's is measured; docs/preprocessing.md, "Electronic cleansing").

#include "leapcast/prep/cleanse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <glm/common.hpp>

namespace leapcast::prep {

namespace {

constexpr int kAirHu = -1000;
// How far from tissue_hu a value must be before it cannot be tissue: three times the noise of a
// typical CT (about 20 HU).
constexpr double kTissueBandHu = 60.0;

// A box of the volume's grid with one byte per voxel, indexed by volume coordinates.
struct Box {
  glm::ivec3 lo{0}, n{0};
  std::vector<uint8_t> m;

  Box(glm::ivec3 lo_, glm::ivec3 hi_) : lo(lo_), n(hi_ - lo_ + 1), m(count()) {}
  size_t count() const { return size_t(n.x) * size_t(n.y) * size_t(n.z); }
  bool inside(glm::ivec3 p) const {
    return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x < lo.x + n.x && p.y < lo.y + n.y &&
           p.z < lo.z + n.z;
  }
  size_t at(glm::ivec3 p) const {
    const glm::ivec3 q = p - lo;
    return (size_t(q.z) * size_t(n.y) + size_t(q.y)) * size_t(n.x) + size_t(q.x);
  }
  uint8_t get(glm::ivec3 p) const { return inside(p) ? m[at(p)] : 0; }
  glm::ivec3 point(size_t i) const {
    return lo + glm::ivec3(int(i % size_t(n.x)), int(i / size_t(n.x) % size_t(n.y)),
                           int(i / (size_t(n.x) * size_t(n.y))));
  }
};

// The box around [lo, hi] grown by `grow` voxels and cut to the grid.
Box grown_box(glm::ivec3 lo, glm::ivec3 hi, int grow, glm::ivec3 dims) {
  return Box(glm::max(lo - grow, glm::ivec3(0)), glm::min(hi + grow, dims - 1));
}

// Cube dilation by r voxels, one axis at a time.
Box dilate(const Box& src, int r) {
  Box cur = src;
  for (int axis = 0; axis < 3; ++axis) {
    Box next = cur;
    const int len = cur.n[axis];
    const size_t stride = axis == 0 ? 1 : (axis == 1 ? size_t(cur.n.x) : size_t(cur.n.x) * cur.n.y);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, cur.count()), [&](const auto& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) {
        if (cur.m[i]) continue;
        // The voxel's coordinate along this axis, from its linear index inside the box.
        const int c = int((i / stride) % size_t(len));
        uint8_t v = 0;
        for (int d = -r; d <= r && !v; ++d) {
          if (d == 0 || c + d < 0 || c + d >= len) continue;
          v = cur.m[size_t(ptrdiff_t(i) + ptrdiff_t(d) * ptrdiff_t(stride))];
        }
        next.m[i] = v;
      }
    });
    cur = std::move(next);
  }
  return cur;
}

constexpr glm::ivec3 kAxes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// Tagged fluid: the voxels at or above fluid_hu reached, through 6-connected such voxels, from one
// within r voxels of the air lumen. Its box is the fluid's bounding box; each voxel holds its
// pool's number (1 to 255; pools past the 255th share the last number).
Box flood_fluid(const Volume& v, const LumenSegmentation& air, const CleanseOptions& o) {
  const glm::ivec3 d = v.dims;
  Box near_air = grown_box(air.stats.bbox_min, air.stats.bbox_max, o.rim_voxels, d);
  for (int z = near_air.lo.z; z < near_air.lo.z + near_air.n.z; ++z)
    for (int y = near_air.lo.y; y < near_air.lo.y + near_air.n.y; ++y)
      for (int x = near_air.lo.x; x < near_air.lo.x + near_air.n.x; ++x)
        near_air.m[near_air.at({x, y, z})] = air.mask[v.index(x, y, z)];
  near_air = dilate(near_air, o.rim_voxels);

  std::vector<uint8_t> pool(v.voxel_count(), 0);
  std::vector<glm::ivec3> fluid, stack;
  glm::ivec3 lo = d, hi(-1);
  int pools = 0;
  for (int z = near_air.lo.z; z < near_air.lo.z + near_air.n.z; ++z)
    for (int y = near_air.lo.y; y < near_air.lo.y + near_air.n.y; ++y)
      for (int x = near_air.lo.x; x < near_air.lo.x + near_air.n.x; ++x) {
        const size_t seed = v.index(x, y, z);
        if (!near_air.m[near_air.at({x, y, z})] || v.hu[seed] < o.fluid_hu || pool[seed]) continue;
        const auto id = static_cast<uint8_t>(std::min(++pools, 255));
        pool[seed] = id;
        stack.push_back({x, y, z});
        while (!stack.empty()) {
          const glm::ivec3 p = stack.back();
          stack.pop_back();
          fluid.push_back(p);
          lo = glm::min(lo, p);
          hi = glm::max(hi, p);
          for (const glm::ivec3& a : kAxes) {
            for (const glm::ivec3 q : {p - a, p + a}) {
              if (!v.contains(q.x, q.y, q.z)) continue;
              const size_t i = v.index(q.x, q.y, q.z);
              if (pool[i] || v.hu[i] < o.fluid_hu) continue;
              pool[i] = id;
              stack.push_back(q);
            }
          }
        }
      }
  if (fluid.empty()) return Box({0, 0, 0}, {-1, -1, -1});
  Box out(lo, hi);
  for (const glm::ivec3& p : fluid) out.m[out.at(p)] = pool[v.index(p.x, p.y, p.z)];
  return out;
}

// Gravity: "up" is the signed axis along which the most rim voxels have air above and fluid
// below, each within r voxels; -1 when no voxel has (a pool without a level).
int up_direction(const Box& rim, const Box& air, const Box& fluid, int r) {
  size_t votes[6] = {};
  for (size_t i = 0; i < rim.count(); ++i) {
    if (!rim.m[i]) continue;
    const glm::ivec3 p = rim.point(i);
    if (air.get(p)) continue;
    for (int dir = 0; dir < 6; ++dir) {
      const glm::ivec3 up = (dir % 2 ? -1 : 1) * kAxes[dir / 2];
      bool above = false, below = false;
      for (int k = 1; k <= r; ++k) {
        above = above || air.get(p + k * up);
        below = below || fluid.get(p - k * up) != 0;
      }
      votes[dir] += above && below;
    }
  }
  const size_t* best = std::max_element(votes, votes + 6);
  return *best ? int(best - votes) : -1;
}

// Each pool's level, in voxel units along `up` (a voxel at coordinate c spans c - 0.5 to
// c + 0.5): the median over the voxels with air just above and fluid just below of the height
// their value puts the level at. A pool without such voxels is below its level everywhere.
std::vector<double> pool_levels(const Volume& v, const Box& air, const Box& fluid, glm::ivec3 up,
                                double fluid_hu) {
  std::vector<std::vector<double>> heights(256);
  const Box near = grown_box(fluid.lo, fluid.lo + fluid.n - 1, 1, v.dims);
  for (size_t i = 0; i < near.count(); ++i) {
    const glm::ivec3 p = near.point(i);
    const uint8_t id = fluid.get(p - up);
    if (!id || !air.get(p + up) || air.get(p)) continue;
    const double phi =
        std::clamp((v.hu[v.index(p.x, p.y, p.z)] - kAirHu) / (fluid_hu - kAirHu), 0.0, 1.0);
    heights[id].push_back(double(p.x * up.x + p.y * up.y + p.z * up.z) - 0.5 + phi);
  }
  std::vector<double> level(256, std::numeric_limits<double>::infinity());
  for (size_t id = 1; id < 256; ++id) {
    std::vector<double>& h = heights[id];
    if (h.empty()) continue;
    std::nth_element(h.begin(), h.begin() + ptrdiff_t(h.size() / 2), h.end());
    level[id] = h[h.size() / 2];
  }
  return level;
}

// The pool a rim voxel belongs to: the nearest tagged voxel's, within r voxels.
uint8_t nearest_pool(glm::ivec3 p, const Box& fluid, int r) {
  uint8_t id = 0;
  int best = std::numeric_limits<int>::max();
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int d2 = dx * dx + dy * dy + dz * dz;
        const uint8_t k = fluid.get(p + glm::ivec3(dx, dy, dz));
        if (k && d2 < best) {
          best = d2;
          id = k;
        }
      }
  return id;
}

// Whether p has air on one side and fluid on the other, next to it along an axis other than the
// vertical one (up_dir / 2; every axis when there is no level).
bool between_across(glm::ivec3 p, int up_dir, const Box& air, const Box& fluid) {
  for (int k = 0; k < 3; ++k) {
    if (up_dir >= 0 && k == up_dir / 2) continue;
    const glm::ivec3 a = kAxes[k];
    if ((air.get(p - a) && fluid.get(p + a)) || (fluid.get(p - a) && air.get(p + a))) return true;
  }
  return false;
}

// The fluid's own value: the median HU of the tagged voxels whose six neighbours are all tagged,
// so the rim's mixtures do not pull it down (all tagged voxels when the pool has no interior).
int interior_median(const Volume& v, const Box& fluid) {
  std::vector<int16_t> inner, all;
  for (size_t i = 0; i < fluid.count(); ++i) {
    if (!fluid.m[i]) continue;
    const glm::ivec3 p = fluid.point(i);
    const int16_t hu = v.hu[v.index(p.x, p.y, p.z)];
    all.push_back(hu);
    bool interior = true;
    for (const glm::ivec3& a : kAxes) interior = interior && fluid.get(p - a) && fluid.get(p + a);
    if (interior) inner.push_back(hu);
  }
  std::vector<int16_t>& use = inner.empty() ? all : inner;
  std::nth_element(use.begin(), use.begin() + ptrdiff_t(use.size() / 2), use.end());
  return use[use.size() / 2];
}

}  // namespace

void CleanseOptions::validate() const {
  const auto in_range = [](int hu) { return hu >= Volume::kMinHu && hu <= Volume::kMaxHu; };
  if (!in_range(fluid_hu))
    throw InputError("cleanse: fluid_hu " + std::to_string(fluid_hu) + " is outside the HU range");
  if (!in_range(tissue_hu))
    throw InputError("cleanse: tissue_hu " + std::to_string(tissue_hu) +
                     " is outside the HU range");
  if (fluid_hu <= tissue_hu)
    throw InputError("cleanse: fluid_hu (" + std::to_string(fluid_hu) +
                     ") must be above tissue_hu (" + std::to_string(tissue_hu) + ")");
  if (tissue_hu <= lumen.threshold_hu)
    throw InputError("cleanse: tissue_hu (" + std::to_string(tissue_hu) +
                     ") must be above the lumen threshold (" + std::to_string(lumen.threshold_hu) +
                     ")");
  if (rim_voxels < 1 || rim_voxels > 4)
    throw InputError("cleanse: rim_voxels must be in [1, 4], got " + std::to_string(rim_voxels));
}

Volume cleanse_volume(const Volume& volume, const CleanseOptions& o, CleanseStats* stats) {
  o.validate();
  volume.validate("cleansing");
  const LumenSegmentation air = segment_lumen(volume, o.lumen);
  const Box fluid = flood_fluid(volume, air, o);
  Volume out = volume;
  CleanseStats st;
  if (fluid.count() == 0) {
    if (stats) *stats = st;
    return out;
  }
  // The fluid, its rim, and the air near them, each in a box around the pools.
  const glm::ivec3 d = volume.dims, fhi = fluid.lo + fluid.n - 1;
  Box rim = grown_box(fluid.lo, fhi, o.rim_voxels, d);
  for (size_t i = 0; i < fluid.count(); ++i)
    if (fluid.m[i]) rim.m[rim.at(fluid.point(i))] = 1;
  rim = dilate(rim, o.rim_voxels);
  Box air_near = grown_box(fluid.lo, fhi, 2 * o.rim_voxels, d);
  for (size_t i = 0; i < air_near.count(); ++i) {
    const glm::ivec3 p = air_near.point(i);
    air_near.m[i] = air.mask[volume.index(p.x, p.y, p.z)];
  }

  // Gravity and each pool's level, from the voxels between air and fluid.
  st.fluid_hu = interior_median(volume, fluid);
  const double fl = st.fluid_hu, tissue = o.tissue_hu;
  const int up_dir = up_direction(rim, air_near, fluid, o.rim_voxels);
  const glm::ivec3 up = up_dir < 0 ? glm::ivec3(0) : (up_dir % 2 ? -1 : 1) * kAxes[up_dir / 2];
  const std::vector<double> level =
      up_dir < 0 ? std::vector<double>(256, std::numeric_limits<double>::infinity())
                 : pool_levels(volume, air_near, fluid, up, fl);

  // A voxel's tissue fraction t, given the fraction phi of it below its pool's level: its lumen
  // part is phi fluid and 1 - phi air, so its value is t tissue + (1 - t) lumen.
  const auto lumen_of = [&](double phi) { return phi * fl + (1.0 - phi) * kAirHu; };
  const auto tissue_of = [&](double hu, double phi) {
    return std::clamp((hu - lumen_of(phi)) / (tissue - lumen_of(phi)), 0.0, 1.0);
  };
  const auto hu_at = [&](glm::ivec3 p) {
    return volume.contains(p.x, p.y, p.z) ? double(volume.hu[volume.index(p.x, p.y, p.z)]) : tissue;
  };
  for (size_t i = 0; i < rim.count(); ++i) {
    if (!rim.m[i]) continue;
    const glm::ivec3 p = rim.point(i);
    const size_t vi = volume.index(p.x, p.y, p.z);
    if (air.mask[vi]) continue;
    const bool tagged = fluid.get(p) != 0;
    st.fluid_voxels += tagged;
    const uint8_t id = nearest_pool(p, fluid, o.rim_voxels);
    const double c = up_dir < 0 ? 0.0 : glm::dvec3(p)[up_dir / 2] * (up_dir % 2 ? -1.0 : 1.0);
    const double phi = std::clamp(level[id] - (c - 0.5), 0.0, 1.0);
    // Air and fluid side by side across a vertical face (where a pool ends in the open lumen):
    // the voxel between them is their mixture, unless its value could be tissue (a thin fold
    // between air and fluid looks the same), which is kept.
    const double hu = volume.hu[vi];
    if (phi > 0.0 && std::abs(hu - tissue) > kTissueBandHu &&
        between_across(p, up_dir, air_near, fluid)) {
      out.hu[vi] = kAirHu;
      ++st.level_voxels;
      continue;
    }
    // Wholly below the level and not above tissue, a voxel holds no fluid: air below the level
    // past a pool's end, or fat.
    if (phi == 1.0 && hu <= tissue) continue;
    double t = tissue_of(hu, phi);
    // Where the lumen part's value is near the tissue's, the value cannot tell them apart: lean
    // on the voxels above and below, which lie wholly on one side of the level.
    const double sure = std::min(1.0, std::abs(tissue - lumen_of(phi)) / 200.0);
    if (sure < 1.0) {
      const double around = 0.5 * (tissue_of(hu_at(p + up), 0.0) + tissue_of(hu_at(p - up), 1.0));
      t = sure * t + (1.0 - sure) * around;
    }
    const auto v = static_cast<int16_t>(std::lround(t * tissue + (1.0 - t) * kAirHu));
    st.level_voxels += phi > 0.0 && phi < 1.0;
    st.unmixed_voxels += v != out.hu[vi] && !tagged;
    out.hu[vi] = v;
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace leapcast::prep
