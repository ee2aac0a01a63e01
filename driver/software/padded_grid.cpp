#include "padded_grid.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xxhash.h>

#include "leapcast/huge_pages.hpp"

namespace leapcast::software {

std::string brick_sizes() {
  std::string out;
  for (int log2 = kMinBrickLog2; log2 <= kMaxBrickLog2; ++log2) {
    if (log2 > kMinBrickLog2) out += log2 == kMaxBrickLog2 ? " or " : ", ";
    out += std::to_string(1 << log2);
  }
  return out;
}

PaddedLayout::PaddedLayout(glm::ivec3 data_dims, GridOrder grid_order, int log2)
    : dims(data_dims), padded(data_dims + glm::ivec3(2 * kPad)), order(grid_order) {
  if (order == GridOrder::kRows) {
    address.sy = padded.x;
    address.sz = padded.x * padded.y;
    count_ = size_t(address.sz) * size_t(padded.z);
    return;
  }
  if (log2 < kMinBrickLog2 || log2 > kMaxBrickLog2) {
    throw std::invalid_argument("padded grid: bricks must have " + brick_sizes() +
                                " cells per edge, got 2^" + std::to_string(log2));
  }
  brick_log2 = log2;
  const int cells = 1 << log2, edge = cells + 1;
  // Every padded voxel may be a lowest corner, so the bricks cover them all.
  bricks = (padded + glm::ivec3(cells - 1)) / cells;
  address.shift = log2;
  address.mask = cells - 1;
  address.sy = edge;
  address.sz = edge * edge;
  address.brick_size = edge * edge * edge;
  address.bricks_x = bricks.x;
  address.bricks_xy = bricks.x * bricks.y;
  count_ = size_t(address.brick_size) * size_t(bricks.x) * size_t(bricks.y) * size_t(bricks.z);
}

void* huge_page_allocate(size_t bytes, bool huge) {
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes < kHuge) {
    void* p = std::calloc(std::max<size_t>(bytes, 1), 1);
    if (p == nullptr) throw std::bad_alloc();
    return p;
  }
  // Fresh anonymous pages are zero, and a page is only backed once it is written. The mapping is
  // over-allocated by one huge page and trimmed to a 2 MiB-aligned start.
  const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
  void* raw =
      mmap(nullptr, rounded + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto base = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t aligned = (base + kHuge - 1) & ~(kHuge - 1);
  if (aligned > base) munmap(raw, aligned - base);
  const uintptr_t end = base + rounded + kHuge;
  if (end > aligned + rounded) {
    munmap(reinterpret_cast<void*>(aligned + rounded), end - aligned - rounded);
  }
  void* p = reinterpret_cast<void*>(aligned);
  // Only a hint: without huge pages the grid works the same, just with more TLB misses.
  if (huge) madvise(p, rounded, MADV_HUGEPAGE);
  return p;
}

void huge_page_deallocate(void* p, size_t bytes) {
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes < kHuge) {
    std::free(p);
  } else {
    munmap(p, (bytes + kHuge - 1) / kHuge * kHuge);
  }
}

namespace {

// Runs body(z) for every padded slice z in [0, padded.z), threaded.
template <class Body>
void for_slices(int count, Body body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, count), [&](const tbb::blocked_range<int>& r) {
    for (int z = r.begin(); z < r.end(); ++z) body(z);
  });
}

}  // namespace

// Calls run(dst, px, py, pz, n) for every run of voxels along x that `layout` stores one after
// another and that lies inside the padded grid: padded voxels (px .. px + n - 1, py, pz) are at
// storage dst .. dst + n - 1. Brick aprons past the grid are not visited. Threaded.
template <class Run>
void for_each_run(const PaddedLayout& layout, Run run) {
  const glm::ivec3 n = layout.padded;
  const GridAddress& A = layout.address;
  if (layout.order == GridOrder::kRows) {
    for_slices(n.z, [&](int pz) {
      for (int py = 0; py < n.y; ++py) run(size_t(A.at(0, py, pz)), 0, py, pz, n.x);
    });
    return;
  }
  const int cells = 1 << layout.brick_log2, edge = cells + 1;
  for_slices(layout.bricks.z * layout.bricks.y, [&](int row) {
    const int bz = row / layout.bricks.y, by = row % layout.bricks.y;
    for (int bx = 0; bx < layout.bricks.x; ++bx) {
      const int px = bx * cells, width = std::min(edge, n.x - px);
      const size_t brick = size_t(A.at(px, by * cells, bz * cells));
      for (int lz = 0; lz < edge && bz * cells + lz < n.z; ++lz) {
        for (int ly = 0; ly < edge && by * cells + ly < n.y; ++ly) {
          run(brick + size_t(lz * A.sz + ly * A.sy), px, by * cells + ly, bz * cells + lz, width);
        }
      }
    }
  });
}

template <class T>
GridVector<T> reorder(const GridVector<T>& rows, const PaddedLayout& layout) {
  if (layout.order == GridOrder::kRows) return rows;
  const PaddedLayout R(layout.dims);
  GridVector<T> out(layout.size());  // zero, aprons included
  for_each_run(layout, [&](size_t dst, int px, int py, int pz, int n) {
    std::copy_n(&rows[size_t(R.at(px, py, pz))], n, &out[dst]);
  });
  return out;
}
template GridVector<VoxelRecord> reorder(const GridVector<VoxelRecord>&, const PaddedLayout&);
template GridVector<uint16_t> reorder(const GridVector<uint16_t>&, const PaddedLayout&);
template GridVector<uint8_t> reorder(const GridVector<uint8_t>&, const PaddedLayout&);

namespace {

// The records' difference lanes and cell_max from the values in row order, which `value(i)`
// reads at row index i (zero in the padding). dst_index(run_dst, i) is where the record of row
// index i goes. Only the difference lanes are written, so `value` may read the records' own value
// lanes while other threads fill their neighbours' differences.
template <class Value>
void fill_differences(const Value& value, const PaddedLayout& L, PaddedVolume& out, bool sobel,
                      GridVector<uint16_t>& cell_max) {
  const ptrdiff_t sy = L.address.sy, sz = L.address.sz;
  // Neighbours beyond the padded grid are zeros too, and so is everything next to them: only
  // voxels at least one voxel inside the padded grid get a non-zero record.
  const auto central = [&](ptrdiff_t i, VoxelRecord& r) {
    r.dx = int16_t(value(i + 1) - value(i - 1));
    r.dy = int16_t(value(i + sy) - value(i - sy));
    r.dz = int16_t(value(i + sz) - value(i - sz));
  };
  // Integer weights 1 2 1 across each of the two other axes sum to 16; halved, the lane is
  // kSobelLaneScale times the normalised Sobel difference.
  const auto smoothed = [&](ptrdiff_t i, ptrdiff_t along, ptrdiff_t u, ptrdiff_t w) {
    static constexpr int kW[3] = {1, 2, 1};
    int sum = 0;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const ptrdiff_t j = i + a * u + b * w;
        sum += kW[a + 1] * kW[b + 1] * (int(value(j + along)) - int(value(j - along)));
      }
    return int16_t(sum >= 0 ? (sum + 1) / 2 : -((-sum + 1) / 2));
  };
  const auto record = [&](ptrdiff_t i, VoxelRecord& r) {
    if (!sobel) return central(i, r);
    r.dx = smoothed(i, 1, sy, sz);
    r.dy = smoothed(i, sy, 1, sz);
    r.dz = smoothed(i, sz, 1, sy);
  };
  const glm::ivec3 n = L.padded;
  const bool rows = out.layout.order == GridOrder::kRows;
  for_each_run(out.layout, [&](size_t dst, int px, int py, int pz, int count) {
    if (pz < 1 || pz > n.z - 2 || py < 1 || py > n.y - 2) return;
    const ptrdiff_t row = L.at(px, py, pz);  // x runs contiguously in row order too
    for (int j = std::max(0, 1 - px); j < count && px + j <= n.x - 2; ++j) {
      VoxelRecord& r = out.records[dst + size_t(j)];
      if (!rows) r.v = int16_t(value(row + j));
      record(row + j, r);
    }
  });
  for_slices(n.z - 1, [&](int z) {
    for (int y = 0; y < n.y - 1; ++y) {
      for (int x = 0; x < n.x - 1; ++x) {
        const ptrdiff_t i = z * sz + y * sy + x;
        cell_max[i] =
            std::max({value(i), value(i + 1), value(i + sy), value(i + sy + 1), value(i + sz),
                      value(i + sz + 1), value(i + sz + sy), value(i + sz + sy + 1)});
      }
    }
  });
}

}  // namespace

PaddedVolume pad_volume(const Volume& volume, GridOrder order, int brick_log2, bool sobel) {
  PaddedVolume out;
  out.layout = PaddedLayout(volume.dims, order, brick_log2);
  // Straight into the layout's order, bricks and aprons included: no copy of the largest grid.
  // The grid starts zero, so only the records that can be non-zero are written.
  out.records.resize(out.layout.size());
  const PaddedLayout L(volume.dims);
  GridVector<uint16_t> cell_max(L.size());
  // The values in row order, where neighbours are fixed strides apart: in row order the records'
  // own value lanes, written first; in bricks a grid of their own (zero, padding included).
  const auto fill_values = [&](auto store) {
    for_slices(volume.dims.z, [&](int z) {
      for (int y = 0; y < volume.dims.y; ++y) {
        const int16_t* in = &volume.hu[volume.index(0, y, z)];
        const ptrdiff_t row = L.index(0, y, z);
        for (int x = 0; x < volume.dims.x; ++x) store(row + x, voxel12(in[x]));
      }
    });
  };
  if (order == GridOrder::kRows) {
    VoxelRecord* rec = out.records.data();
    fill_values([rec](ptrdiff_t i, uint16_t v) { rec[i].v = int16_t(v); });
    fill_differences([rec](ptrdiff_t i) { return uint16_t(rec[i].v); }, L, out, sobel, cell_max);
    out.cell_max = std::move(cell_max);
  } else {
    GridVector<uint16_t> value(L.size());
    uint16_t* val = value.data();
    fill_values([val](ptrdiff_t i, uint16_t v) { val[i] = v; });
    fill_differences([val](ptrdiff_t i) { return val[i]; }, L, out, sobel, cell_max);
    out.cell_max = reorder(cell_max, out.layout);
    out.cell_max_rows = std::move(cell_max);
  }
  return out;
}

namespace {

using Bytes16 = uint8_t __attribute__((vector_size(16)));

Bytes16 load16(const uint8_t* p) {
  Bytes16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
Bytes16 min16(Bytes16 a, Bytes16 b) {
  return a < b ? a : b;
}
Bytes16 max16(Bytes16 a, Bytes16 b) {
  return a > b ? a : b;
}

// One separable pass of the chessboard transform along an axis whose neighbours are `stride`
// cells apart: out(p) = min over k of max(|k|, in(p + k * stride)), for one row of `width` (>= 64)
// contiguous cells at position `line` of `count`. Lines beyond the grid read `cap_row`. Each
// 64-cell chunk runs k only up to its own largest value: beyond that nothing can improve, so
// tissue and the lumen finish after a few k and only wide empty space runs to the cap. The last
// chunk overlaps the one before it when width is not a multiple of 64 (same values either way).
void chessboard_pass(const uint8_t* in, uint8_t* out, ptrdiff_t stride, int count, int width,
                     int line, const uint8_t* cap_row) {
  constexpr int kChunk = 64, kVecs = kChunk / 16;
  const uint8_t* row = in + ptrdiff_t(line) * stride;
  uint8_t* dst = out + ptrdiff_t(line) * stride;
  for (int c = 0; c < width; c += kChunk) {
    const int x0 = std::min(c, width - kChunk);
    Bytes16 best[kVecs], ero[kVecs];
    Bytes16 m{};
    for (int v = 0; v < kVecs; ++v) {
      best[v] = ero[v] = load16(row + x0 + 16 * v);
      m = max16(m, best[v]);
    }
    int top = 0;
    for (int j = 0; j < 16; ++j) top = std::max(top, int(m[j]));
    for (int k = 1; k < top; ++k) {
      const uint8_t* lo = line - k >= 0 ? row - k * stride + x0 : cap_row;
      const uint8_t* hi = line + k < count ? row + k * stride + x0 : cap_row;
      Bytes16 kk;
      for (int j = 0; j < 16; ++j) kk[j] = uint8_t(k);
      Bytes16 mm{};
      // ero is the minimum of `in` over lines line - k .. line + k.
      for (int v = 0; v < kVecs; ++v) {
        ero[v] = min16(ero[v], min16(load16(lo + 16 * v), load16(hi + 16 * v)));
        best[v] = min16(best[v], max16(kk, ero[v]));
        mm = max16(mm, best[v]);
      }
      top = 0;
      for (int j = 0; j < 16; ++j) top = std::max(top, int(mm[j]));
    }
    std::memcpy(dst + x0, best, sizeof best);
  }
}

// The same for rows narrower than one chunk (small test volumes).
void chessboard_pass_narrow(const uint8_t* in, uint8_t* out, ptrdiff_t stride, int count, int width,
                            int line, const uint8_t* cap_row) {
  const uint8_t* row = in + ptrdiff_t(line) * stride;
  uint8_t* dst = out + ptrdiff_t(line) * stride;
  for (int x = 0; x < width; ++x) {
    int best = row[x], ero = row[x];
    for (int k = 1; k < best; ++k) {
      const int lo = line - k >= 0 ? row[x - k * stride] : cap_row[x];
      const int hi = line + k < count ? row[x + k * stride] : cap_row[x];
      ero = std::min({ero, lo, hi});
      best = std::min(best, std::max(k, ero));
    }
    dst[x] = uint8_t(best);
  }
}

}  // namespace

namespace {

// The y and z passes of the chessboard transform on an nx x ny x nz row grid whose x pass is in
// `a`; the result ends in `a`, `b` is scratch of the same size.
void chessboard_yz(uint8_t* a, uint8_t* b, int nx, int ny, int nz, uint8_t cap) {
  const ptrdiff_t sy = nx, sz = ptrdiff_t(nx) * ny;
  const std::vector<uint8_t> cap_row(size_t(nx), cap);
  const auto pass = nx >= 64 ? &chessboard_pass : &chessboard_pass_narrow;
  // y within each slice (a -> b), then z across slices (b -> a).
  for_slices(nz, [&](int z) {
    for (int y = 0; y < ny; ++y)
      pass(&a[size_t(z * sz)], &b[size_t(z * sz)], sy, ny, nx, y, cap_row.data());
  });
  for_slices(nz, [&](int z) {
    for (int y = 0; y < ny; ++y)
      pass(&b[size_t(y * sy)], &a[size_t(y * sy)], sz, nz, nx, z, cap_row.data());
  });
}

}  // namespace

GridVector<uint8_t> cell_distance(const PaddedVolume& volume, int transparent_max) {
  // The sweeps run along rows, so in row order; bricks get the result reordered.
  const PaddedLayout L(volume.layout.dims);
  const uint16_t* cell_max = volume.cell_max_row_data();
  const int nx = L.padded.x, ny = L.padded.y, nz = L.padded.z;
  const ptrdiff_t sy = L.address.sy, sz = L.address.sz;
  const uint8_t cap = uint8_t(kCellDistanceCap);
  GridVector<uint8_t> a(L.size()), b(L.size());
  // x: the exact 1D distance by a forward and a backward sweep.
  for_slices(nz, [&](int z) {
    for (int y = 0; y < ny; ++y) {
      const uint16_t* m = &cell_max[size_t(z * sz + y * sy)];
      uint8_t* o = &a[size_t(z * sz + y * sy)];
      int d = cap;
      for (int x = 0; x < nx; ++x) {
        d = m[x] > transparent_max ? 0 : std::min(d + 1, int(cap));
        o[x] = uint8_t(d);
      }
      d = cap;
      for (int x = nx - 1; x >= 0; --x) {
        d = m[x] > transparent_max ? 0 : std::min(d + 1, int(cap));
        o[x] = uint8_t(std::min(int(o[x]), d));
      }
    }
  });
  chessboard_yz(a.data(), b.data(), nx, ny, nz, cap);
  return volume.layout.order == GridOrder::kRows ? a : reorder(a, volume.layout);
}

CellBricks cell_bricks(const PaddedVolume& volume) {
  const PaddedLayout L(volume.layout.dims);
  const uint16_t* cell_max = volume.cell_max_row_data();
  constexpr int kEdge = 1 << kCellBrickLog2;
  CellBricks out;
  out.dims = (L.padded + glm::ivec3(kEdge - 1)) / kEdge;
  const size_t count = size_t(out.dims.x) * size_t(out.dims.y) * size_t(out.dims.z);
  out.lo.assign(count, 0);
  out.hi.assign(count, 0);
  const ptrdiff_t sy = L.address.sy, sz = L.address.sz;
  const int bx = out.dims.x;
  const int nx = L.padded.x;
  for_slices(out.dims.z, [&](int z) {
    // The brick row's cells folded over its y and z first (contiguous, vectorised), then over x.
    std::vector<uint16_t> lo(static_cast<size_t>(nx)), hi(static_cast<size_t>(nx));
    for (int y = 0; y < out.dims.y; ++y) {
      std::fill(lo.begin(), lo.end(), uint16_t(0xFFFF));
      std::fill(hi.begin(), hi.end(), uint16_t(0));
      for (int cz = z * kEdge; cz < std::min(z * kEdge + kEdge, L.padded.z); ++cz) {
        for (int cy = y * kEdge; cy < std::min(y * kEdge + kEdge, L.padded.y); ++cy) {
          const uint16_t* m = &cell_max[size_t(cz * sz + cy * sy)];
          for (int x = 0; x < nx; ++x) {
            lo[size_t(x)] = std::min(lo[size_t(x)], m[x]);
            hi[size_t(x)] = std::max(hi[size_t(x)], m[x]);
          }
        }
      }
      const size_t row = (size_t(z) * size_t(out.dims.y) + size_t(y)) * size_t(bx);
      for (int b = 0; b < bx; ++b) {
        uint16_t l = 0xFFFF, h = 0;
        for (int x = b * kEdge; x < std::min(b * kEdge + kEdge, nx); ++x) {
          l = std::min(l, lo[size_t(x)]);
          h = std::max(h, hi[size_t(x)]);
        }
        out.lo[row + size_t(b)] = l;
        out.hi[row + size_t(b)] = h;
      }
    }
  });
  return out;
}

void cell_distance_bricks(const PaddedVolume& volume, const CellBricks& bricks, int transparent_max,
                          GridVector<uint8_t>* out) {
  const PaddedLayout L(volume.layout.dims);
  const uint16_t* cell_max = volume.cell_max_row_data();
  constexpr int kEdge = 1 << kCellBrickLog2;
  const glm::ivec3 nb = bricks.dims;
  const size_t count = size_t(nb.x) * size_t(nb.y) * size_t(nb.z);
  if (bricks.lo.size() != count || nb != (L.padded + glm::ivec3(kEdge - 1)) / kEdge) {
    throw std::invalid_argument("cell_distance_bricks: the brick summary is of another volume");
  }
  // Brick distance D in bricks; D - 1 bricks of transparent cells then surround the brick on
  // every side, so a cell at local position l is at least (D - 1) * kEdge + 1 + min_a min(l_a,
  // kEdge - 1 - l_a) cells from any cell that is not transparent. Saturating D at `cap` bricks
  // already reaches kCellDistanceCap cells.
  constexpr int kCap = (kCellDistanceCap - 1 + kEdge - 1) / kEdge + 1;
  static_assert((kCap - 1) * kEdge + 1 >= kCellDistanceCap);
  // 0: not transparent anywhere, 1: mixed, 2: all transparent.
  std::vector<uint8_t> kind(count), d(count), scratch(count);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 14), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const bool clear = bricks.hi[i] <= transparent_max;
      kind[i] = clear ? 2 : (bricks.lo[i] > transparent_max ? 0 : 1);
      d[i] = clear ? uint8_t(kCap) : 0;
    }
  });
  // x pass on the brick grid, then y and z as for the cells.
  for_slices(nb.z, [&](int z) {
    for (int y = 0; y < nb.y; ++y) {
      uint8_t* o = &d[(size_t(z) * size_t(nb.y) + size_t(y)) * size_t(nb.x)];
      int run = kCap;
      for (int x = 0; x < nb.x; ++x) {
        run = o[x] == 0 ? 0 : std::min(run + 1, kCap);
        o[x] = uint8_t(run);
      }
      run = kCap;
      for (int x = nb.x - 1; x >= 0; --x) {
        run = o[x] == 0 ? 0 : std::min(run + 1, kCap);
        o[x] = uint8_t(std::min(int(o[x]), run));
      }
    }
  });
  chessboard_yz(d.data(), scratch.data(), nb.x, nb.y, nb.z, uint8_t(kCap));

  // Per brick, what its cells get: 0 (solid), kMixed (each cell's own test), or the bound of its
  // boundary cells; the cells inside the brick's central 2x2x2 get one more.
  constexpr uint8_t kMixed = 0xFF;
  static_assert(kCellDistanceCap + 1 < kMixed);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 14), [&](const auto& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      kind[i] = kind[i] == 0   ? uint8_t(0)
                : kind[i] == 1 ? kMixed
                               : uint8_t(std::min((int(d[i]) - 1) * kEdge + 1, kCellDistanceCap));
    }
  });
  const bool rows = volume.layout.order == GridOrder::kRows;
  GridVector<uint8_t> row_grid;
  GridVector<uint8_t>& cells = rows ? *out : row_grid;
  cells.resize(L.size());
  const int nx = L.padded.x, ny = L.padded.y, nz = L.padded.z;
  const ptrdiff_t sy = L.address.sy, sz = L.address.sz;
  const int whole = nx / kEdge;  // bricks that lie wholly inside a row; the rest cell by cell
  const auto cap = [](int v) { return uint32_t(std::min(v, kCellDistanceCap)); };
  for_slices(nz, [&](int z) {
    const int lz = z & (kEdge - 1);
    const bool in_z = lz != 0 && lz != kEdge - 1;
    for (int y = 0; y < ny; ++y) {
      const int ly = y & (kEdge - 1);
      const bool inner = in_z && ly != 0 && ly != kEdge - 1;
      const uint8_t* level =
          &kind[(size_t(z >> kCellBrickLog2) * size_t(nb.y) + size_t(y >> kCellBrickLog2)) *
                size_t(nb.x)];
      const size_t row = size_t(z * sz + y * sy);
      uint8_t* o = &cells[row];
      const uint16_t* m = &cell_max[row];
      const auto one = [&](int x) {
        const int v = level[x >> kCellBrickLog2];
        const int lx = x & (kEdge - 1);
        if (v == kMixed) return uint32_t(m[x] > transparent_max ? 0 : 1);
        if (v == 0) return uint32_t(0);
        return cap(v + (inner && lx != 0 && lx != kEdge - 1 ? 1 : 0));
      };
      for (int bx = 0; bx < whole; ++bx) {
        const int x0 = bx * kEdge, v = level[bx];
        uint32_t w;
        if (v == 0) {
          w = 0;
        } else if (v == kMixed) {
          w = one(x0) | one(x0 + 1) << 8 | one(x0 + 2) << 16 | one(x0 + 3) << 24;
        } else {
          const uint32_t e = cap(v), c = inner ? cap(v + 1) : e;
          w = e | c << 8 | c << 16 | e << 24;  // little-endian: x0 first
        }
        std::memcpy(o + x0, &w, sizeof w);
      }
      for (int x = whole * kEdge; x < nx; ++x) o[x] = uint8_t(one(x));
    }
  });
  // The allocation's slack past the last cell is read by 64-bit gathers but never used.
  std::fill(cells.begin() + ptrdiff_t(size_t(nz) * size_t(sz)), cells.end(), uint8_t(0));
  if (!rows) *out = reorder(row_grid, volume.layout);
}

PaddedDistance pad_distance(const DistanceField& field, double unit_mm, GridOrder order,
                            int brick_log2) {
  PaddedDistance d;
  d.layout = PaddedLayout(field.dims);
  d.units.resize(d.layout.size());  // zero: padding and wall need no writes
  d.unit_mm = unit_mm;
  d.max_mm = 65535.0 * d.unit_mm;
  const double inv_unit = 1.0 / d.unit_mm;
  for_slices(field.dims.z, [&](int z) {
    for (int y = 0; y < field.dims.y; ++y) {
      const float* in = &field.ds_mm[(static_cast<size_t>(z) * field.dims.y + y) * field.dims.x];
      uint16_t* out = &d.units[d.layout.index(0, y, z)];
      for (int x = 0; x < field.dims.x; ++x) {
        // The conversion truncates, which is floor() for the values >= 0 it sees: without SSE4.1
        // std::floor is a library call per voxel, a second of the first leap frame.
        const double units = static_cast<double>(in[x]) * inv_unit;
        // NaN and negatives are treated as wall: no leap. Ds is 0 beyond the lumen, most of the
        // volume, and a page holding only zeros is never written.
        const uint16_t u = units >= 0.0 ? static_cast<uint16_t>(std::min(units, 65535.0)) : 0;
        if (u != 0) out[x] = u;
      }
    }
  });
  if (order != GridOrder::kRows) {
    d.layout = PaddedLayout(field.dims, order, brick_log2);
    d.units = reorder(d.units, d.layout);
  }
  return d;
}

namespace {

constexpr char kGridMagic[8] = {'L', 'C', 'G', 'R', 'I', 'D', '\r', '\n'};
// 1: the first layout (this header, the data at 4096, XXH3 of 8 MiB chunks). A file is keyed by
// what its grid was built from, not by the code that built it, so a change to what a grid holds
// (pad_volume's records or cell_max, the Ds units' rounding, the cell distance) must bump this
// too, or files an older build kept would be mapped as if they were this build's.
constexpr uint32_t kGridFileVersion = 1;
constexpr size_t kHashChunk = size_t(8) << 20;

// The header as stored (little-endian, as the grids themselves), zero-padded to kGridFileHeader.
struct GridFileHeader {
  char magic[8];
  uint32_t version;
  uint32_t kind;
  int32_t dims[3];
  int32_t order;
  int32_t brick_log2;
  uint32_t elem_size;
  uint64_t count;
  uint64_t source;
  double unit_mm;
  uint32_t flags;
  uint32_t reserved;
  uint64_t checksum;  // content_hash of the data
};
static_assert(sizeof(GridFileHeader) <= MappedGrid::kGridFileHeader);

GridFileHeader header_of(const GridFileKey& key) {
  GridFileHeader h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, kGridMagic, sizeof h.magic);
  h.version = kGridFileVersion;
  h.kind = key.kind;
  for (int a = 0; a < 3; ++a) h.dims[a] = key.dims[a];
  h.order = key.order == GridOrder::kRows ? 0 : 1;
  h.brick_log2 = key.brick_log2;
  h.elem_size = key.elem_size;
  h.count = key.count;
  h.source = key.source;
  h.unit_mm = key.unit_mm;
  h.flags = key.flags;
  return h;
}

// Combines per-chunk hashes in chunk order, so the result does not depend on the threading.
uint64_t combine(const std::vector<uint64_t>& parts) {
  return XXH3_64bits(parts.data(), parts.size() * sizeof(uint64_t));
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

uint64_t content_hash(const void* data, size_t bytes) {
  const size_t chunks = (bytes + kHashChunk - 1) / kHashChunk;
  std::vector<uint64_t> part(chunks);
  const auto* p = static_cast<const unsigned char*>(data);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const auto& r) {
    for (size_t c = r.begin(); c != r.end(); ++c) {
      const size_t b = c * kHashChunk;
      part[c] = XXH3_64bits(p + b, std::min(kHashChunk, bytes - b));
    }
  });
  return combine(part);
}

uint64_t field_key(const DistanceField& field) {
  if (field.content_key != 0) return field.content_key;
  return XXH3_64bits(field.ds_mm.data(), field.ds_mm.size() * sizeof(float));
}

MappedGrid::~MappedGrid() {
  munmap(const_cast<void*>(base_), map_bytes_);
}

std::shared_ptr<const MappedGrid> map_grid_file(const std::string& path, const GridFileKey& key,
                                                std::string* why) {
  why->clear();
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (f.fd < 0) {
    if (errno != ENOENT) *why = "cannot open it (" + std::string(std::strerror(errno)) + ")";
    return nullptr;
  }
  const size_t data_bytes = size_t(key.count) * key.elem_size;
  const size_t total = MappedGrid::kGridFileHeader + data_bytes;
  struct stat st {};
  if (::fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *why = "not a regular file";
    return nullptr;
  }
  GridFileHeader h;
  if (size_t(st.st_size) < sizeof h || ::pread(f.fd, &h, sizeof h, 0) != ssize_t(sizeof h)) {
    *why = "truncated header";
    return nullptr;
  }
  if (std::memcmp(h.magic, kGridMagic, sizeof kGridMagic) != 0) {
    *why = "not a leapcast grid file";
    return nullptr;
  }
  if (h.version != kGridFileVersion) {
    *why = "grid file version " + std::to_string(h.version) + ", not " +
           std::to_string(kGridFileVersion);
    return nullptr;
  }
  GridFileHeader want = header_of(key);
  want.checksum = h.checksum;
  if (std::memcmp(&h, &want, sizeof h) != 0) {
    *why = h.source != want.source ? "built from another volume or field (stale)"
                                   : "built for another grid layout, size or step";
    return nullptr;
  }
  if (size_t(st.st_size) != total) {
    *why = "truncated or overlong: " + std::to_string(st.st_size) + " bytes, not " +
           std::to_string(total);
    return nullptr;
  }
  // pread copies from the page cache into a small buffer per thread: the checksum is verified
  // without the grid's pages entering this process's resident set.
  const size_t chunks = (data_bytes + kHashChunk - 1) / kHashChunk;
  std::vector<uint64_t> part(chunks);
  std::vector<char> failed(chunks, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const auto& r) {
    std::vector<unsigned char> buf(kHashChunk);
    for (size_t c = r.begin(); c != r.end(); ++c) {
      const size_t b = c * kHashChunk, n = std::min(kHashChunk, data_bytes - b);
      size_t got = 0;
      while (got < n) {
        const ssize_t k =
            ::pread(f.fd, buf.data() + got, n - got, off_t(MappedGrid::kGridFileHeader + b + got));
        if (k <= 0) break;
        got += size_t(k);
      }
      if (got != n) failed[c] = 1;
      part[c] = XXH3_64bits(buf.data(), n);
    }
  });
  if (std::find(failed.begin(), failed.end(), 1) != failed.end()) {
    *why = "read error";
    return nullptr;
  }
  if (combine(part) != h.checksum) {
    *why = "its checksum does not match its data (corrupt)";
    return nullptr;
  }
  void* base = mmap(nullptr, total, PROT_READ, MAP_SHARED, f.fd, 0);
  if (base == MAP_FAILED) {
    *why = "cannot map it (" + std::string(std::strerror(errno)) + ")";
    return nullptr;
  }
  return std::make_shared<const MappedGrid>(base, total);
}

void write_grid_file(const std::string& path, const GridFileKey& key, const void* data) {
  const size_t data_bytes = size_t(key.count) * key.elem_size;
  GridFileHeader h = header_of(key);
  h.checksum = content_hash(data, data_bytes);
  std::vector<char> head(MappedGrid::kGridFileHeader, 0);
  std::memcpy(head.data(), &h, sizeof h);
  // Hidden beside the target, as io::AtomicFile names its temporaries.
  const size_t slash = path.find_last_of('/');
  const size_t base = slash == std::string::npos ? 0 : slash + 1;
  std::string tmp = path.substr(0, base) + "." + path.substr(base) + ".tmp-XXXXXX";
  Fd f;
  f.fd = ::mkstemp(tmp.data());
  if (f.fd < 0) {
    throw std::runtime_error(path + ": cannot create a grid file (" + std::strerror(errno) + ")");
  }
  ::fchmod(f.fd, 0644);  // mkstemp's 0600 would hide the cache from other users of the data
  const auto put = [&](const char* p, size_t n) {
    while (n > 0) {
      const ssize_t k = ::write(f.fd, p, n);
      if (k <= 0) return false;
      p += k;
      n -= size_t(k);
    }
    return true;
  };
  const bool ok = put(head.data(), head.size()) &&
                  put(static_cast<const char*>(data), data_bytes) && ::close(f.fd) == 0;
  f.fd = -1;
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot write a grid file (" + err + ")");
  }
}

}  // namespace leapcast::software
