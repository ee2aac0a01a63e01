#include "leapcast/nav/geodesic.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

namespace leapcast::nav {
namespace {

struct Neighbour {
  glm::ivec3 d;
  double len_mm;
};

std::array<Neighbour, 26> neighbours(const glm::dvec3& sp) {
  std::array<Neighbour, 26> n{};
  int k = 0;
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) {
        if (x == 0 && y == 0 && z == 0) continue;
        n[size_t(k++)] = {glm::ivec3(x, y, z), glm::length(glm::dvec3(x, y, z) * sp)};
      }
  return n;
}

}  // namespace

glm::ivec3 voxel_of_index(const glm::ivec3& dims, uint32_t index) {
  const uint32_t nx = uint32_t(dims.x), ny = uint32_t(dims.y);
  return {int(index % nx), int((index / nx) % ny), int(index / (nx * ny))};
}

GeodesicResult geodesic(const DistanceField& ds, const std::vector<glm::ivec3>& sources,
                        const GeodesicOptions& o) {
  const glm::ivec3 dims = ds.dims;
  const size_t n = ds.ds_mm.size();
  GeodesicResult r;
  r.dist.assign(n, kUnreached);
  if (o.keep_parents) r.parent.assign(n, 255);
  const auto passable = [&](size_t i) {
    return ds.ds_mm[i] > 0.0f && double(ds.ds_mm[i]) >= o.min_ds_mm;
  };
  const auto nb = neighbours(ds.spacing_mm);
  const double ds_ref = std::max(1e-6, double(*std::max_element(ds.ds_mm.begin(), ds.ds_mm.end())));

  using Item = std::pair<float, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (const glm::ivec3& s : sources) {
    if (s.x < 0 || s.y < 0 || s.z < 0 || s.x >= dims.x || s.y >= dims.y || s.z >= dims.z) continue;
    const size_t i = (size_t(s.z) * size_t(dims.y) + size_t(s.y)) * size_t(dims.x) + size_t(s.x);
    if (!passable(i)) continue;
    r.dist[i] = 0.0f;
    heap.push({0.0f, uint32_t(i)});
  }
  if (heap.empty()) throw InputError("geodesic: no source voxel lies in the passable lumen");

  const bool penalised = o.penalty_power != 0.0;
  float best = -1.0f;
  while (!heap.empty()) {
    const auto [d, i] = heap.top();
    heap.pop();
    if (d > r.dist[i]) continue;
    ++r.reached;
    if (d > best) {
      best = d;
      r.farthest = i;
    }
    const glm::ivec3 v = voxel_of_index(dims, i);
    const float ds_i = ds.ds_mm[i];
    for (size_t k = 0; k < nb.size(); ++k) {
      const glm::ivec3 w = v + nb[k].d;
      if (w.x < 0 || w.y < 0 || w.z < 0 || w.x >= dims.x || w.y >= dims.y || w.z >= dims.z)
        continue;
      const size_t j = (size_t(w.z) * size_t(dims.y) + size_t(w.y)) * size_t(dims.x) + size_t(w.x);
      if (!passable(j)) continue;
      double wgt = nb[k].len_mm;
      if (penalised) {
        const double de = std::min(ds_i, ds.ds_mm[j]);
        wgt *= std::pow(ds_ref / (de + o.eps_mm), o.penalty_power);
      }
      const float nd = float(double(d) + wgt);
      if (nd < r.dist[j]) {
        r.dist[j] = nd;
        if (o.keep_parents) r.parent[j] = uint8_t(25 - k);  // the opposite offset points back
        heap.push({nd, uint32_t(j)});
      }
    }
  }
  return r;
}

std::vector<glm::ivec3> trace_parents(const DistanceField& ds, const GeodesicResult& r,
                                      glm::ivec3 voxel) {
  const auto nb = neighbours(ds.spacing_mm);
  std::vector<glm::ivec3> path;
  const glm::ivec3 dims = ds.dims;
  for (size_t guard = 0; guard <= r.dist.size(); ++guard) {
    path.push_back(voxel);
    const size_t i =
        (size_t(voxel.z) * size_t(dims.y) + size_t(voxel.y)) * size_t(dims.x) + size_t(voxel.x);
    if (r.dist[i] == kUnreached) throw InputError("geodesic: the end voxel was not reached");
    const uint8_t p = r.parent[i];
    if (p == 255) return path;
    voxel += nb[p].d;
  }
  throw std::logic_error("geodesic: parent chain has a cycle");
}

}  // namespace leapcast::nav
