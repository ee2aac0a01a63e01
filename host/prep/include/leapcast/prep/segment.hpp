// Lumen segmentation: the air the camera flies through, as one 6-connected component.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/edt.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::prep {

// One 6-connected component of the voxels with HU < threshold.
struct AirComponent {
  size_t voxels = 0;
  glm::ivec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};  // inclusive voxel bounds
  glm::ivec3 first_voxel{0, 0, 0};                  // the first voxel in memory order
  // Air outside the body touches the x or y faces of the grid; a lumen does not (the trachea may
  // leave through the top z slice, so z faces do not disqualify).
  bool touches_xy_border = false;
  bool touches_z_min = false, touches_z_max = false;
};

// Every component, largest first (ties: first in memory order first).
std::vector<AirComponent> air_components(const Volume& volume, int threshold_hu);

enum class LumenTarget {
  // The largest component that does not touch the x/y faces: the colon, the pipe, or with the
  // default threshold in a chest CT the lungs together with the airways.
  kLargestEnclosed,
  // For chest CT at the airway threshold: of the components that do not touch the x/y faces,
  // the largest that reaches the top (highest-z) slice, where the trachea leaves the scan;
  // falls back to kLargestEnclosed if none does.
  kAirway,
};

struct LumenOptions {
  // Lumen voxels are those with HU strictly below this. -700 keeps every lumen voxel at or below
  // -701, inside the range the default "wall" TF (transparent up to -600 HU) hides, so Ds is
  // valid for it; it is well above air (about -1000 +- noise) and well below soft tissue.
  int threshold_hu = -700;
  LumenTarget target = LumenTarget::kLargestEnclosed;
  // A voxel inside the lumen; when set it decides the component (target is ignored).
  std::optional<glm::ivec3> seed;
};

// Airways only: the threshold at which lung parenchyma (about -850 HU) falls out.
LumenOptions airway_options();

struct LumenStats {
  size_t voxels = 0;
  glm::ivec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  glm::ivec3 seed{0, 0, 0};     // a voxel of the component
  int max_hu = Volume::kMinHu;  // highest HU inside, clamped to the 12-bit range
  int threshold_hu = -700;
  size_t components = 0;           // air components at this threshold
  size_t enclosed_components = 0;  // of them, not touching the x/y faces
};

struct LumenSegmentation {
  std::vector<uint8_t> mask;  // 1 = lumen, one byte per voxel
  LumenStats stats;
};

// Throws InputError when the volume is invalid, the seed is outside the grid or not below the
// threshold, or no component qualifies.
LumenSegmentation segment_lumen(const Volume& volume, const LumenOptions& options = {});

// Ds of the lumen: the EDT of the mask, with lumen_max_hu and lumen_threshold_hu from the
// segmentation and kind "lumen".
DistanceField lumen_distance_field(const Volume& volume, const LumenSegmentation& lumen,
                                   const ProgressFn& progress = {});

}  // namespace leapcast::prep
