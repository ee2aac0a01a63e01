// A CT volume on a regular grid: the one type every reader, phantom and backend shares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace leapcast {

// Thrown for every user-facing input problem (bad file, bad scene, bad option). The message is
// one line that names the problem; the CLI prints it and exits non-zero.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Index space: voxel (i, j, k) has its centre at world position origin_mm + (i, j, k) * spacing_mm.
// The grid axes are the world axes (readers that meet oblique orientations either resample or
// refuse; they never silently shear). x varies fastest in memory.
struct Volume {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing_mm{1.0, 1.0, 1.0};
  glm::dvec3 origin_mm{0.0, 0.0, 0.0};
  std::vector<int16_t> hu;  // CT value in Hounsfield units, one per voxel

  // Lowest and highest HU the renderer's 12-bit voxel format can hold (VolumePro-style:
  // stored value = HU + 1024, clamped to 0..4095).
  static constexpr int kMinHu = -1024;
  static constexpr int kMaxHu = 3071;

  size_t voxel_count() const {
    return static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  }
  size_t index(int x, int y, int z) const {
    return (static_cast<size_t>(z) * static_cast<size_t>(dims.y) + static_cast<size_t>(y)) *
               static_cast<size_t>(dims.x) +
           static_cast<size_t>(x);
  }
  bool contains(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < dims.x && y < dims.y && z < dims.z;
  }
  int16_t at(int x, int y, int z) const { return hu[index(x, y, z)]; }
  glm::dvec3 world_of_index(const glm::dvec3& ijk) const { return origin_mm + ijk * spacing_mm; }
  glm::dvec3 index_of_world(const glm::dvec3& mm) const { return (mm - origin_mm) / spacing_mm; }

  // Throws InputError unless dims are positive, spacing is finite and positive, and the voxel
  // buffer has exactly dims.x*dims.y*dims.z entries.
  void validate(const std::string& what) const;
};

// A voxel's value in the 12-bit renderer format.
inline uint16_t voxel12(int hu) {
  int v = hu - Volume::kMinHu;
  return static_cast<uint16_t>(v < 0 ? 0 : (v > 4095 ? 4095 : v));
}

}  // namespace leapcast
