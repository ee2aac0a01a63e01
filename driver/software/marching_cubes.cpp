#include "marching_cubes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>

namespace leapcast {
namespace software {

namespace {

// A cube edge as its lower corner and its axis: slot = corner * 3 + axis (12 of 24 slots used).
constexpr int kSlots = 24;
constexpr int kMaxTriangles = 12;

struct CaseTable {
  std::array<uint8_t, 256> count{};
  std::array<std::array<int8_t, kMaxTriangles * 3>, 256> slot{};
};

int slot_between(int a, int b) {
  const int diff = a ^ b;
  const int axis = diff == 1 ? 0 : (diff == 2 ? 1 : 2);
  return std::min(a, b) * 3 + axis;
}

// The two cube faces an edge slot lies on, as axis * 2 + side.
std::array<int, 2> faces_of(int slot) {
  const int corner = slot / 3, axis = slot % 3;
  std::array<int, 2> f{};
  int n = 0;
  for (int a = 0; a < 3; ++a) {
    if (a != axis) f[size_t(n++)] = a * 2 + ((corner >> a) & 1);
  }
  return f;
}

bool share_face(int s0, int s1) {
  const auto a = faces_of(s0), b = faces_of(s1);
  return a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1];
}

// Cuts ears off the loop, never along a chord whose two ends lie on one cube face: such a chord
// would lie in the face, where the neighbouring cell may draw the same chord, and the edge would
// then be used four times. Loops have at most 12 vertices, so backtracking is cheap.
bool triangulate(const std::vector<int>& poly, std::vector<std::array<int, 3>>* out) {
  const size_t n = poly.size();
  if (n < 3) return n == 0;
  if (n == 3) {
    out->push_back({poly[0], poly[1], poly[2]});
    return true;
  }
  for (size_t i = 0; i < n; ++i) {
    const int prev = poly[(i + n - 1) % n], cur = poly[i], next = poly[(i + 1) % n];
    if (share_face(prev, next)) continue;
    std::vector<int> rest;
    for (size_t k = 0; k < n; ++k) {
      if (k != i) rest.push_back(poly[k]);
    }
    const size_t keep = out->size();
    out->push_back({prev, cur, next});
    if (triangulate(rest, out)) return true;
    out->resize(keep);
  }
  return false;
}

CaseTable build_table() {
  CaseTable t;
  for (int c = 0; c < 256; ++c) {
    const auto in = [c](int k) { return ((c >> k) & 1) != 0; };
    // next[s]: where the segment that starts on edge s ends. Each face is walked
    // counter-clockwise seen from outside the cube; a segment runs from the edge where a run of
    // inside corners begins to the edge where it ends, so the outside lies on its left.
    std::array<int, kSlots> next;
    next.fill(-1);
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        static constexpr int kCcw[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        static constexpr int kCw[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
        int ring[4];
        for (int i = 0; i < 4; ++i) {
          const int* uv = side == 1 ? kCcw[i] : kCw[i];
          ring[i] = (side << axis) | (uv[0] << u) | (uv[1] << v);
        }
        for (int i = 0; i < 4; ++i) {
          if (in(ring[i]) || !in(ring[(i + 1) % 4])) continue;
          int j = (i + 1) % 4;
          while (in(ring[(j + 1) % 4])) j = (j + 1) % 4;
          next[slot_between(ring[i], ring[(i + 1) % 4])] = slot_between(ring[j], ring[(j + 1) % 4]);
        }
      }
    }
    std::array<bool, kSlots> done{};
    int n = 0;
    for (int s = 0; s < kSlots; ++s) {
      if (next[s] < 0 || done[s]) continue;
      std::vector<int> loop;
      for (int e = s; !done[e]; e = next[e]) {
        if (next[e] < 0) throw std::logic_error("marching_cubes: open loop in the case table");
        done[e] = true;
        loop.push_back(e);
      }
      // The loop winds clockwise around the inside seen from outside the cube; triangles cut
      // from it in its own order keep the normal pointing to the outside values.
      std::vector<std::array<int, 3>> tris;
      if (!triangulate(loop, &tris)) {
        throw std::logic_error("marching_cubes: a loop has no triangulation off the faces");
      }
      for (const auto& tri : tris) {
        if (n == kMaxTriangles) throw std::logic_error("marching_cubes: case table overflow");
        for (int j = 0; j < 3; ++j) t.slot[c][size_t(n * 3 + j)] = int8_t(tri[size_t(j)]);
        ++n;
      }
    }
    t.count[c] = uint8_t(n);
  }
  return t;
}

const CaseTable& table() {
  static const CaseTable t = build_table();
  return t;
}

// The grid of the support box: grid point g is voxel g - 1, and the ring of points around the
// volume reads 0.
struct Grid {
  const Volume* vol;
  int nx, ny, nz;  // grid points per axis (dims + 2)
  size_t layer;    // points per z layer
  double iso;

  void load(int gz, uint16_t* out) const {
    std::fill(out, out + layer, uint16_t(0));
    if (gz == 0 || gz == nz - 1) return;
    for (int y = 1; y < ny - 1; ++y) {
      const int16_t* src = vol->hu.data() + vol->index(0, y - 1, gz - 1);
      uint16_t* dst = out + size_t(y) * size_t(nx) + 1;
      for (int x = 0; x < nx - 2; ++x) dst[x] = voxel12(src[x]);
    }
  }
};

// Numbers the crossing edges owned by the points of layer gz (x and y edges in the layer, z edges
// to the next layer) from `base` in raster order, axis fastest. ids gets -1 where nothing crosses;
// with out != nullptr the vertices are written too. Returns the count.
uint32_t number_layer(const Grid& g, int gz, const uint16_t* cur, const uint16_t* up, uint32_t base,
                      int32_t* ids, SurfaceMesh* out) {
  uint32_t n = 0;
  const glm::dvec3 o = g.vol->origin_mm, sp = g.vol->spacing_mm;
  for (int y = 0; y < g.ny; ++y) {
    for (int x = 0; x < g.nx; ++x) {
      const size_t p = size_t(y) * size_t(g.nx) + size_t(x);
      const double v0 = cur[p];
      const bool in0 = v0 > g.iso;
      const double nb[3] = {x + 1 < g.nx ? double(cur[p + 1]) : v0,
                            y + 1 < g.ny ? double(cur[p + size_t(g.nx)]) : v0,
                            up ? double(up[p]) : v0};
      for (int a = 0; a < 3; ++a) {
        int32_t id = -1;
        if ((nb[a] > g.iso) != in0) {
          id = int32_t(base + n);
          if (out) {
            const double t = (g.iso - v0) / (nb[a] - v0);
            glm::dvec3 q(x - 1, y - 1, gz - 1);
            q[a] += t;
            out->vertices[base + n] = glm::vec3(o + q * sp);
          }
          ++n;
        }
        if (ids) ids[3 * p + size_t(a)] = id;
      }
    }
  }
  return n;
}

int cell_case(const Grid& g, const uint16_t* lo, const uint16_t* hi, size_t p) {
  const size_t nx = size_t(g.nx);
  // Bit k is corner (k & 1, (k >> 1) & 1, (k >> 2) & 1). Spelt out rather than looped over a
  // local array: GCC 12's sanitizer build reports that array as uninitialised.
  const auto in = [&](uint16_t v, int k) { return (double(v) > g.iso ? 1 : 0) << k; };
  return in(lo[p], 0) | in(lo[p + 1], 1) | in(lo[p + nx], 2) | in(lo[p + nx + 1], 3) |
         in(hi[p], 4) | in(hi[p + 1], 5) | in(hi[p + nx], 6) | in(hi[p + nx + 1], 7);
}

}  // namespace

int marching_cubes_case_triangles(int inside) {
  if (inside < 0 || inside > 255) throw std::out_of_range("marching_cubes: case outside 0..255");
  return table().count[size_t(inside)];
}

}  // namespace software

SurfaceMesh extract_surface(const Volume& volume, double iso) {
  using namespace software;
  volume.validate("marching_cubes: volume");
  if (!std::isfinite(iso)) throw InputError("marching_cubes: iso value is not finite");
  const CaseTable& tab = table();
  Grid g{&volume, volume.dims.x + 2, volume.dims.y + 2, volume.dims.z + 2, 0, iso};
  g.layer = size_t(g.nx) * size_t(g.ny);
  const int layers = g.nz;
  const int cell_layers = g.nz - 1;

  // Pass 1: vertices owned by each layer and triangles of each cell layer.
  std::vector<uint32_t> vcount(size_t(layers) + 1, 0), tcount(size_t(layers) + 1, 0);
  const int grain = std::max(2, layers / std::max(1, 4 * tbb::this_task_arena::max_concurrency()));
  tbb::parallel_for(
      tbb::blocked_range<int>(0, layers, grain),
      [&](const tbb::blocked_range<int>& r) {
        std::vector<uint16_t> a(g.layer), b(g.layer);
        g.load(r.begin(), a.data());
        for (int z = r.begin(); z < r.end(); ++z) {
          const bool top = z + 1 >= layers;
          if (!top) g.load(z + 1, b.data());
          vcount[size_t(z)] =
              number_layer(g, z, a.data(), top ? nullptr : b.data(), 0, nullptr, nullptr);
          if (z < cell_layers) {
            uint32_t n = 0;
            for (int y = 0; y + 1 < g.ny; ++y) {
              for (int x = 0; x + 1 < g.nx; ++x) {
                n += tab.count[size_t(
                    cell_case(g, a.data(), b.data(), size_t(y) * size_t(g.nx) + size_t(x)))];
              }
            }
            tcount[size_t(z)] = n;
          }
          a.swap(b);
        }
      },
      tbb::simple_partitioner());

  std::vector<uint32_t> vbase(size_t(layers) + 1, 0), tbase(size_t(layers) + 1, 0);
  for (int z = 0; z < layers; ++z) {
    if (uint64_t(vbase[size_t(z)]) + vcount[size_t(z)] > uint64_t(INT32_MAX) ||
        uint64_t(tbase[size_t(z)]) + tcount[size_t(z)] > uint64_t(UINT32_MAX)) {
      throw InputError("marching_cubes: the surface has too many vertices or triangles");
    }
    vbase[size_t(z) + 1] = vbase[size_t(z)] + vcount[size_t(z)];
    tbase[size_t(z) + 1] = tbase[size_t(z)] + tcount[size_t(z)];
  }
  SurfaceMesh mesh;
  mesh.vertices.resize(vbase[size_t(layers)]);
  mesh.triangles.resize(tbase[size_t(layers)]);

  // Pass 2: number and place the vertices, then emit the triangles with the shared ids.
  tbb::parallel_for(
      tbb::blocked_range<int>(0, layers, grain),
      [&](const tbb::blocked_range<int>& r) {
        std::vector<uint16_t> v0(g.layer), v1(g.layer), v2(g.layer);
        std::vector<int32_t> ids0(3 * g.layer), ids1(3 * g.layer);
        const auto up_of = [&](int z, std::vector<uint16_t>& buf) -> const uint16_t* {
          if (z + 1 >= layers) return nullptr;
          g.load(z + 1, buf.data());
          return buf.data();
        };
        const int z0 = r.begin();
        g.load(z0, v0.data());
        const uint16_t* up = up_of(z0, v1);
        number_layer(g, z0, v0.data(), up, vbase[size_t(z0)], ids0.data(), &mesh);
        for (int z = z0; z < r.end(); ++z) {
          // Here v0 holds layer z, v1 layer z + 1 (if any), ids0 the ids of layer z.
          if (z >= cell_layers) break;
          const uint16_t* up2 = up_of(z + 1, v2);
          number_layer(g, z + 1, v1.data(), up2, vbase[size_t(z) + 1], ids1.data(),
                       z + 1 < r.end() ? &mesh : nullptr);
          uint32_t out = tbase[size_t(z)];
          for (int y = 0; y + 1 < g.ny; ++y) {
            for (int x = 0; x + 1 < g.nx; ++x) {
              const size_t p = size_t(y) * size_t(g.nx) + size_t(x);
              const int c = cell_case(g, v0.data(), v1.data(), p);
              const int nt = tab.count[size_t(c)];
              for (int k = 0; k < nt; ++k) {
                uint32_t tri[3];
                for (int j = 0; j < 3; ++j) {
                  const int s = tab.slot[size_t(c)][size_t(k * 3 + j)];
                  const int corner = s / 3, axis = s % 3;
                  const size_t q =
                      p + size_t(corner & 1) + size_t((corner >> 1) & 1) * size_t(g.nx);
                  const int32_t* ids = (corner & 4) ? ids1.data() : ids0.data();
                  tri[j] = uint32_t(ids[3 * q + size_t(axis)]);
                }
                mesh.triangles[out++] = glm::uvec3(tri[0], tri[1], tri[2]);
              }
            }
          }
          v0.swap(v1);
          v1.swap(v2);
          ids0.swap(ids1);
        }
      },
      tbb::simple_partitioner());
  return mesh;
}

double SurfaceMesh::area() const {
  double a = 0.0;
  for (const glm::uvec3& t : triangles) {
    const glm::dvec3 p0(vertices[t.x]), p1(vertices[t.y]), p2(vertices[t.z]);
    a += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
  }
  return a;
}

double SurfaceMesh::signed_volume() const {
  double v = 0.0;
  for (const glm::uvec3& t : triangles) {
    const glm::dvec3 p0(vertices[t.x]), p1(vertices[t.y]), p2(vertices[t.z]);
    v += glm::dot(p0, glm::cross(p1, p2)) / 6.0;
  }
  return v;
}

}  // namespace leapcast
