#include "padded_grid.hpp"

#include <algorithm>
#include <cmath>
#include <new>

#include <sys/mman.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace leapcast::software {

PaddedLayout::PaddedLayout(glm::ivec3 data_dims)
    : dims(data_dims),
      padded(data_dims + glm::ivec3(2 * kPad)),
      stride_y(padded.x),
      stride_z(static_cast<ptrdiff_t>(padded.x) * padded.y) {}

void* huge_page_allocate(size_t bytes) {
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes < kHuge) return ::operator new(bytes);
  const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
  void* p = ::operator new(rounded, std::align_val_t(kHuge));
  // Only a hint: without huge pages the grid works the same, just with more TLB misses.
  madvise(p, rounded, MADV_HUGEPAGE);
  return p;
}

void huge_page_deallocate(void* p, size_t bytes) {
  constexpr size_t kHuge = size_t(2) << 20;
  if (bytes < kHuge) {
    ::operator delete(p);
  } else {
    ::operator delete(p, std::align_val_t(kHuge));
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

PaddedVolume pad_volume(const Volume& volume) {
  PaddedVolume out;
  const PaddedLayout& L = out.layout = PaddedLayout(volume.dims);
  std::vector<uint16_t> value(L.size(), 0);
  for_slices(volume.dims.z, [&](int z) {
    for (int y = 0; y < volume.dims.y; ++y) {
      const int16_t* in = &volume.hu[volume.index(0, y, z)];
      uint16_t* row = &value[L.index(0, y, z)];
      for (int x = 0; x < volume.dims.x; ++x) row[x] = voxel12(in[x]);
    }
  });
  out.records.assign(L.size(), VoxelRecord{0, 0, 0, 0});
  out.cell_max.assign(L.size(), 0);
  const ptrdiff_t sy = L.stride_y, sz = L.stride_z;
  // Neighbours beyond the padded grid are zeros too, and so is everything next to them.
  for_slices(L.padded.z, [&](int z) {
    if (z == 0 || z == L.padded.z - 1) return;
    for (int y = 1; y < L.padded.y - 1; ++y) {
      for (int x = 1; x < L.padded.x - 1; ++x) {
        const ptrdiff_t i = z * sz + y * sy + x;
        out.records[i] = {int16_t(value[i]), int16_t(value[i + 1] - value[i - 1]),
                          int16_t(value[i + sy] - value[i - sy]),
                          int16_t(value[i + sz] - value[i - sz])};
      }
    }
  });
  for_slices(L.padded.z - 1, [&](int z) {
    for (int y = 0; y < L.padded.y - 1; ++y) {
      for (int x = 0; x < L.padded.x - 1; ++x) {
        const ptrdiff_t i = z * sz + y * sy + x;
        out.cell_max[i] =
            std::max({value[i], value[i + 1], value[i + sy], value[i + sy + 1], value[i + sz],
                      value[i + sz + 1], value[i + sz + sy], value[i + sz + sy + 1]});
      }
    }
  });
  return out;
}

PaddedDistance pad_distance(const DistanceField& field, double unit_mm) {
  PaddedDistance d;
  d.layout = PaddedLayout(field.dims);
  d.units.assign(d.layout.size(), 0);
  d.unit_mm = unit_mm;
  d.max_mm = 65535.0 * d.unit_mm;
  const double inv_unit = 1.0 / d.unit_mm;
  for_slices(field.dims.z, [&](int z) {
    for (int y = 0; y < field.dims.y; ++y) {
      const float* in = &field.ds_mm[(static_cast<size_t>(z) * field.dims.y + y) * field.dims.x];
      uint16_t* out = &d.units[d.layout.index(0, y, z)];
      for (int x = 0; x < field.dims.x; ++x) {
        const double units = std::floor(static_cast<double>(in[x]) * inv_unit);
        // NaN and negatives are treated as wall: no leap.
        out[x] = units >= 0.0 ? static_cast<uint16_t>(std::min(units, 65535.0)) : 0;
      }
    }
  });
  return d;
}

}  // namespace leapcast::software
