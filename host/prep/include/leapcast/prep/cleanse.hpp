// Electronic cleansing: tagged fluid in the lumen becomes air, so the wall under it is seen as wall
// and Ds, the camera and the lossless leap extend through the pool.
#pragma once

#include <cstddef>

#include "leapcast/prep/segment.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::prep {

struct CleanseOptions {
  // Voxels at or above this HU that are connected (6-connected) to fluid touching the air lumen
  // are tagged fluid. Above soft tissue and fat, below the tagged fluid of CT colonography
  // (about +300 to +1000 HU with oral contrast). The fluid's own value, for unmixing, is measured.
  int fluid_hu = 200;
  // The wall the fluid lies on, for unmixing the tissue/fluid partial-volume rim.
  int tissue_hu = 45;
  // How far, in voxels, the partial-volume rim around the fluid reaches.
  int rim_voxels = 2;
  // The air lumen the fluid must touch.
  LumenOptions lumen;
  // Throws InputError naming the bad field.
  void validate() const;
};

struct CleanseStats {
  int fluid_hu = 0;           // the fluid's value, measured: the median of the pool's interior
  size_t fluid_voxels = 0;    // tagged fluid made air
  size_t level_voxels = 0;    // air/fluid partial-volume voxels made air
  size_t unmixed_voxels = 0;  // tissue/fluid partial-volume voxels given the tissue/air value
};

// The cleansed copy of the volume. A tagged-fluid or rim voxel that lies between air and fluid
// along one axis (the air/fluid level) becomes air (-1000 HU); any other such voxel above
// tissue_hu is taken as a tissue/fluid mixture and given the value the same mixture of tissue and
// air would have, so pure fluid becomes air and the wall under it keeps its partial-volume ramp. A
// volume without tagged fluid comes back unchanged. Throws InputError for invalid options or
// volume, or when the volume has no air lumen (segment_lumen's errors).
Volume cleanse_volume(const Volume& volume, const CleanseOptions& options = {},
                      CleanseStats* stats = nullptr);

}  // namespace leapcast::prep
