// Turning a file's voxel grid into a Volume whose index axes are the world axes.
//
// World coordinates are patient LPS in mm (x towards the patient's left, y posterior, z
// superior), as in DICOM, ITK/MetaImage and NRRD "left-posterior-superior". A file whose axes are
// each parallel to one world axis (possibly reversed or permuted, e.g. coronal slices) is
// re-indexed by a pure permutation and flip, which moves voxels but never interpolates. A file
// with an oblique axis is refused: the Volume has no direction matrix and must not be sheared.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/volume.hpp"

namespace leapcast::io::detail {

// A file's grid as stored: axis a has dims[a] samples spaced spacing[a] mm apart along the unit
// world direction axis_dir[a]; file voxel (0,0,0) sits at origin.
struct FileGrid {
  glm::ivec3 dims{0, 0, 0};
  std::array<glm::dvec3, 3> axis_dir{glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)};
  glm::dvec3 spacing{1, 1, 1};
  glm::dvec3 origin{0, 0, 0};
};

// Where file voxel (i, j, k) lands in the Volume buffer: base + i*stride[0] + j*stride[1] +
// k*stride[2].
struct AxisMap {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing{1, 1, 1};
  glm::dvec3 origin{0, 0, 0};
  std::array<std::ptrdiff_t, 3> stride{0, 0, 0};
  std::ptrdiff_t base = 0;
  bool identity = true;  // file order already is Volume order
};

// Largest off-axis direction-cosine component accepted as "axis-aligned" (0.057 degrees: under
// 0.3 mm of drift across a 300 mm field of view).
inline constexpr double kAxisTolerance = 1e-3;

// Throws InputError naming path unless every axis is axis-aligned within kAxisTolerance and the
// three axes are distinct.
AxisMap map_to_world_axes(const FileGrid& grid, const std::string& path);

// Volume with dims/spacing/origin from the map and a zero-filled buffer of the right size.
Volume make_volume(const AxisMap& map);

}  // namespace leapcast::io::detail
