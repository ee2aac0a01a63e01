// The potential-field part that both the camera and the renderer use: the lumen distance Ds.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/volume.hpp"

namespace leapcast {

// Ds on the volume grid. ds_mm[v] is the Euclidean distance in mm from the centre of lumen voxel v
// to the centre of the nearest non-lumen voxel of the volume; it is 0 on and beyond the wall.
// Voxels outside the volume are not counted as wall (they read as air, HU -1024).
struct DistanceField {
  glm::ivec3 dims{0, 0, 0};
  glm::dvec3 spacing_mm{1.0, 1.0, 1.0};
  std::vector<float> ds_mm;

  // The highest CT value of any voxel counted as lumen when Ds was built. Leaping with this field
  // is lossless exactly when the transfer function is fully transparent for every value up to and
  // including this one (see TransferFunction::transparent_up_to).
  int lumen_max_hu = Volume::kMinHu;
  // The air threshold the lumen was segmented with (informational; lumen_max_hu is what counts).
  int lumen_threshold_hu = -700;
  // Where the field came from: "lumen" (prep: connected lumen) or "transparent" (rebuilt by a
  // renderer for a TF: every voxel the TF makes transparent).
  std::string kind = "lumen";

  // XXH3-64 of ds_mm's bytes when known (the prep manifest records it), else 0.
  uint64_t content_key = 0;
  // A deferred field: ds_mm is empty and load() reads it. Renderer::set_grid_cache's grids for
  // content_key let a backend render without the values; every other use loads it first.
  std::function<DistanceField()> load;
  bool deferred() const { return ds_mm.empty() && static_cast<bool>(load); }

  float at(int x, int y, int z) const {
    return ds_mm[(static_cast<size_t>(z) * dims.y + y) * dims.x + x];
  }
};

// What check_distance_field() found. A lossless leap trusts Ds completely (rendering-model.md), so
// a field that claims more room than the volume has would silently change the image.
struct FieldCheck {
  bool ok = false;
  std::string problem;       // one line naming the first failing voxel; empty when ok
  size_t lumen_voxels = 0;   // voxels with Ds > 0
  size_t beyond_margin = 0;  // voxels whose Ds exceeds margin_mm, where a lossless leap can start
  float max_ds_mm = 0.0f;
  double margin_mm = 0.0;  // the lossless leap's margin, 1.5 voxel diagonals
  double ms = 0.0;         // how long the check took
};

// One threaded pass over the field and the volume. It passes a field only if its dims and spacing
// are the volume's, every value is finite and >= 0, Ds is 0 wherever the volume's 12-bit value is
// above field.lumen_max_hu (voxels a TF that keeps the lumen clear may still show), and values of
// neighbours along each axis differ by at most their spacing (plus float rounding), as a true
// Euclidean distance's do. These are necessary conditions, not a proof: they bound Ds by the
// axis-path (Manhattan) distance to the nearest visible voxel, not by the Euclidean one. What they
// catch and what they cannot is in docs/reliability.md.
FieldCheck check_distance_field(const DistanceField& field, const Volume& volume);

}  // namespace leapcast
