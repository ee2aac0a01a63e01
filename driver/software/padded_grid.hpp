// The volume and the distance field as the ray loop reads them: zero-padded 16-bit grids.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::software {

// Allocates big grids on 2 MiB boundaries and asks the kernel for transparent huge pages: rays
// step through z slices tens of kB apart, and with 4 kB pages nearly every sample needs a new TLB
// entry.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(size_t n);
  void deallocate(T* p, size_t n);
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};
void* huge_page_allocate(size_t bytes);
void huge_page_deallocate(void* p, size_t bytes);
template <class T>
T* HugePageAllocator<T>::allocate(size_t n) {
  return static_cast<T*>(huge_page_allocate(n * sizeof(T)));
}
template <class T>
void HugePageAllocator<T>::deallocate(T* p, size_t n) {
  huge_page_deallocate(p, n * sizeof(T));
}
template <class T>
using GridVector = std::vector<T, HugePageAllocator<T>>;

// Every sample the loop can touch lies within kPad voxels of the volume: the support box reaches
// one voxel out, a central difference one more, and float rounding of positions a hair beyond.
// With that many voxels of zeros on each side the 8-corner fetch needs no bounds checks, and the
// zeros are exactly "outside the volume reads 0" (air) and "Ds = 0 outside the volume".
inline constexpr int kPad = 3;

// The geometry shared by all padded grids of one volume; x fastest. Padded index (0, 0, 0) is
// volume voxel (-kPad, -kPad, -kPad).
struct PaddedLayout {
  glm::ivec3 dims{0, 0, 0};  // of the data, without padding
  glm::ivec3 padded{0, 0, 0};
  ptrdiff_t stride_y = 0;
  ptrdiff_t stride_z = 0;

  PaddedLayout() : PaddedLayout(glm::ivec3(0)) {}
  explicit PaddedLayout(glm::ivec3 data_dims);
  size_t size() const { return static_cast<size_t>(stride_z) * static_cast<size_t>(padded.z); }
  // Index of volume voxel (x, y, z), each in [-kPad, dims + kPad).
  ptrdiff_t index(int x, int y, int z) const {
    return (z + kPad) * stride_z + (y + kPad) * stride_y + (x + kPad);
  }
};

// One voxel as a shaded sample reads it: its 12-bit value and its central differences
// v(x + e_a) - v(x - e_a) along each axis. The trilinear interpolation of the differences is
// exactly s(p + e_a) - s(p - e_a), so one 8-corner fetch gives the value and the central gradient.
struct alignas(8) VoxelRecord {
  int16_t v, dx, dy, dz;
};

struct PaddedVolume {
  PaddedLayout layout;
  GridVector<VoxelRecord> records;
  // cell_max[index(x, y, z)]: the largest value of the 8 corners of the cell whose lowest corner
  // is voxel (x, y, z). One load decides that a sample is exactly transparent.
  GridVector<uint16_t> cell_max;
};

// The volume in the 12-bit renderer format (HU + 1024, clamped to 0..4095).
PaddedVolume pad_volume(const Volume& volume);

// The chessboard (L-infinity) distance, in cells, from each cell to the nearest cell that is not
// in the TF's transparent prefix (cell_max > transparent_max), saturated at kCellDistanceCap;
// cells beyond the grid count as transparent. Same layout as cell_max. A sample whose cell has
// distance c >= 1 can skip every later sample of its ray that stays within c - 1 cells along each
// axis: those all fall in transparent cells, so the skip is exact for every TF with this
// transparent prefix, with a margin of one cell instead of 1.5 |h| of Ds.
inline constexpr int kCellDistanceCap = 64;
GridVector<uint8_t> cell_distance(const PaddedVolume& volume, int transparent_max);

// Ds quantised to units of `unit_mm`, rounded down and saturated at 65535 units, so the decoded
// distance never exceeds the true one: a leap planned from it is at most as long as from Ds.
struct PaddedDistance {
  PaddedLayout layout;
  GridVector<uint16_t> units;
  double unit_mm = 0.0;
  double max_mm = 0.0;  // the largest decoded distance
};
PaddedDistance pad_distance(const DistanceField& field, double unit_mm);

}  // namespace leapcast::software
