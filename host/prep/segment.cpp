// Connected components on runs: each row of the grid is cut into runs of consecutive air voxels
// (in parallel), runs that share an x range with a run in the row below (y-1) or the slice below
// (z-1) are united, and a component is the set of runs with one root. Runs are far fewer than
// voxels, so the sequential union stays cheap even on 512x512x411 grids.

#include "leapcast/prep/segment.hpp"

#include "leapcast/huge_pages.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <glm/common.hpp>

namespace leapcast::prep {

namespace {

struct Run {
  int x0, x1;  // inclusive
};

struct Labelled {
  std::vector<size_t> row_start;  // runs of row r are [row_start[r], row_start[r + 1])
  std::vector<Run> runs;
  std::vector<uint32_t> label;           // component id per run, ids in order of first appearance
  std::vector<AirComponent> components;  // indexed by id
};

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t find(uint32_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  // The smaller index becomes the root, so a component's root is its first run.
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) {
      parent_[b] = a;
    } else {
      parent_[a] = b;
    }
  }

 private:
  std::vector<uint32_t> parent_;
};

void check_threshold(int threshold_hu) {
  if (threshold_hu <= Volume::kMinHu || threshold_hu > Volume::kMaxHu + 1) {
    throw InputError("lumen: threshold " + std::to_string(threshold_hu) + " HU is outside (" +
                     std::to_string(Volume::kMinHu) + ", " + std::to_string(Volume::kMaxHu + 1) +
                     "]");
  }
}

Labelled label_air(const Volume& v, int threshold_hu) {
  v.validate("lumen segmentation");
  check_threshold(threshold_hu);
  const glm::ivec3 d = v.dims;
  const size_t rows = static_cast<size_t>(d.y) * static_cast<size_t>(d.z);
  const auto row_runs = [&](size_t row, Run* out) {
    const int16_t* hu = v.hu.data() + row * static_cast<size_t>(d.x);
    size_t n = 0;
    int x = 0;
    while (x < d.x) {
      if (hu[x] >= threshold_hu) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < d.x && hu[x] < threshold_hu) ++x;
      if (out) out[n] = {x0, x - 1};
      ++n;
    }
    return n;
  };

  Labelled L;
  L.row_start.assign(rows + 1, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rows, 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t row = r.begin(); row != r.end(); ++row)
                        L.row_start[row + 1] = row_runs(row, nullptr);
                    });
  std::partial_sum(L.row_start.begin(), L.row_start.end(), L.row_start.begin());
  if (L.row_start.back() >= std::numeric_limits<uint32_t>::max()) {
    throw InputError("lumen: too many air runs to label");
  }
  L.runs.resize(L.row_start.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rows, 64),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t row = r.begin(); row != r.end(); ++row)
                        row_runs(row, L.runs.data() + L.row_start[row]);
                    });

  UnionFind uf(L.runs.size());
  const auto connect = [&](size_t row, size_t other) {
    size_t i = L.row_start[row], j = L.row_start[other];
    const size_t ie = L.row_start[row + 1], je = L.row_start[other + 1];
    while (i < ie && j < je) {
      const Run& a = L.runs[i];
      const Run& b = L.runs[j];
      if (a.x0 <= b.x1 && b.x0 <= a.x1)
        uf.unite(static_cast<uint32_t>(i), static_cast<uint32_t>(j));
      if (a.x1 < b.x1) {
        ++i;
      } else {
        ++j;
      }
    }
  };
  for (size_t row = 0; row < rows; ++row) {
    const size_t y = row % static_cast<size_t>(d.y);
    if (y > 0) connect(row, row - 1);
    if (row >= static_cast<size_t>(d.y)) connect(row, row - static_cast<size_t>(d.y));
  }

  L.label.resize(L.runs.size());
  for (size_t row = 0; row < rows; ++row) {
    const int y = static_cast<int>(row % static_cast<size_t>(d.y));
    const int z = static_cast<int>(row / static_cast<size_t>(d.y));
    for (size_t i = L.row_start[row]; i < L.row_start[row + 1]; ++i) {
      const uint32_t root = uf.find(static_cast<uint32_t>(i));
      const Run& run = L.runs[i];
      uint32_t id;
      if (root == i) {
        id = static_cast<uint32_t>(L.components.size());
        AirComponent c;
        c.bbox_min = {run.x0, y, z};
        c.bbox_max = {run.x1, y, z};
        c.first_voxel = {run.x0, y, z};
        L.components.push_back(c);
      } else {
        id = L.label[root];
      }
      L.label[i] = id;
      AirComponent& c = L.components[id];
      c.voxels += static_cast<size_t>(run.x1 - run.x0 + 1);
      c.bbox_min = glm::min(c.bbox_min, glm::ivec3{run.x0, y, z});
      c.bbox_max = glm::max(c.bbox_max, glm::ivec3{run.x1, y, z});
      if (run.x0 == 0 || run.x1 == d.x - 1 || y == 0 || y == d.y - 1) c.touches_xy_border = true;
      if (z == 0) c.touches_z_min = true;
      if (z == d.z - 1) c.touches_z_max = true;
    }
  }
  return L;
}

// Component ids by size, largest first; equal sizes keep their order of appearance.
std::vector<uint32_t> by_size(const std::vector<AirComponent>& comps) {
  std::vector<uint32_t> ids(comps.size());
  std::iota(ids.begin(), ids.end(), 0u);
  std::stable_sort(ids.begin(), ids.end(),
                   [&](uint32_t a, uint32_t b) { return comps[a].voxels > comps[b].voxels; });
  return ids;
}

std::string voxel_text(glm::ivec3 v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

}  // namespace

std::vector<AirComponent> air_components(const Volume& volume, int threshold_hu) {
  const Labelled L = label_air(volume, threshold_hu);
  std::vector<AirComponent> out;
  for (uint32_t id : by_size(L.components)) out.push_back(L.components[id]);
  return out;
}

LumenOptions airway_options() {
  LumenOptions o;
  o.threshold_hu = -900;
  o.target = LumenTarget::kAirway;
  return o;
}

LumenSegmentation segment_lumen(const Volume& volume, const LumenOptions& options) {
  const Labelled L = label_air(volume, options.threshold_hu);
  const glm::ivec3 d = volume.dims;
  const std::string threshold_text = "HU < " + std::to_string(options.threshold_hu);

  size_t enclosed = 0;
  for (const AirComponent& c : L.components) enclosed += c.touches_xy_border ? 0 : 1;

  uint32_t chosen = 0;
  if (options.seed) {
    const glm::ivec3 s = *options.seed;
    if (!volume.contains(s.x, s.y, s.z)) {
      throw InputError("lumen: seed voxel " + voxel_text(s) + " is outside the volume");
    }
    const size_t row =
        static_cast<size_t>(s.z) * static_cast<size_t>(d.y) + static_cast<size_t>(s.y);
    bool found = false;
    for (size_t i = L.row_start[row]; i < L.row_start[row + 1]; ++i) {
      if (L.runs[i].x0 <= s.x && s.x <= L.runs[i].x1) {
        chosen = L.label[i];
        found = true;
      }
    }
    if (!found) {
      throw InputError("lumen: seed voxel " + voxel_text(s) + " has " +
                       std::to_string(volume.at(s.x, s.y, s.z)) + " HU, not " + threshold_text);
    }
  } else {
    const std::vector<uint32_t> order = by_size(L.components);
    bool found = false;
    if (options.target == LumenTarget::kAirway) {
      for (uint32_t id : order) {
        const AirComponent& c = L.components[id];
        if (!c.touches_xy_border && c.touches_z_max) {
          chosen = id;
          found = true;
          break;
        }
      }
    }
    for (size_t k = 0; k < order.size() && !found; ++k) {
      if (!L.components[order[k]].touches_xy_border) {
        chosen = order[k];
        found = true;
      }
    }
    if (!found && L.components.empty()) {
      // Typically a file in raw scanner units (air near 0, not -1000 HU).
      const auto [lo, hi] = std::minmax_element(volume.hu.begin(), volume.hu.end());
      throw InputError("lumen: no voxel has " + threshold_text + " (the values run " +
                       std::to_string(*lo) + ".." + std::to_string(*hi) +
                       "); if they are raw scanner units rather than HU, give --rescale "
                       "SLOPE,INTERCEPT (HU = SLOPE * value + INTERCEPT, e.g. 1,-1024)");
    }
    if (!found) {
      throw InputError("lumen: no air component (" + threshold_text +
                       ") that stays off the volume's x/y faces; give a seed voxel");
    }
  }

  LumenSegmentation out;
  out.mask = zeroed<uint8_t>(volume.voxel_count());
  const size_t rows = static_cast<size_t>(d.y) * static_cast<size_t>(d.z);
  const int max_hu = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, rows, 64), static_cast<int>(Volume::kMinHu),
      [&](const tbb::blocked_range<size_t>& r, int m) {
        for (size_t row = r.begin(); row != r.end(); ++row) {
          const size_t base = row * static_cast<size_t>(d.x);
          for (size_t i = L.row_start[row]; i < L.row_start[row + 1]; ++i) {
            if (L.label[i] != chosen) continue;
            for (int x = L.runs[i].x0; x <= L.runs[i].x1; ++x) {
              out.mask[base + static_cast<size_t>(x)] = 1;
              m = std::max(m, static_cast<int>(volume.hu[base + static_cast<size_t>(x)]));
            }
          }
        }
        return m;
      },
      [](int a, int b) { return std::max(a, b); });

  const AirComponent& c = L.components[chosen];
  out.stats.voxels = c.voxels;
  out.stats.bbox_min = c.bbox_min;
  out.stats.bbox_max = c.bbox_max;
  out.stats.seed = options.seed ? *options.seed : c.first_voxel;
  out.stats.max_hu =
      std::clamp(max_hu, static_cast<int>(Volume::kMinHu), static_cast<int>(Volume::kMaxHu));
  out.stats.threshold_hu = options.threshold_hu;
  out.stats.components = L.components.size();
  out.stats.enclosed_components = enclosed;
  return out;
}

DistanceField lumen_distance_field(const Volume& volume, const LumenSegmentation& lumen,
                                   const ProgressFn& progress) {
  volume.validate("lumen distance field");
  if (lumen.mask.size() != volume.voxel_count()) {
    throw InputError("lumen distance field: mask has " + std::to_string(lumen.mask.size()) +
                     " voxels, the volume " + std::to_string(volume.voxel_count()));
  }
  DistanceField f;
  f.dims = volume.dims;
  f.spacing_mm = volume.spacing_mm;
  f.ds_mm = euclidean_distance_mm(lumen.mask, volume.dims, volume.spacing_mm, progress);
  f.lumen_max_hu = lumen.stats.max_hu;
  f.lumen_threshold_hu = lumen.stats.threshold_hu;
  f.kind = "lumen";
  return f;
}

}  // namespace leapcast::prep
