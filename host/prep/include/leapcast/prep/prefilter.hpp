// Prep-time reconstruction filtering: the volume itself is smoothed before preprocessing, so every
// backend renders the improved volume unchanged (docs/image-quality.md).
#pragma once

#include "leapcast/volume.hpp"

namespace leapcast::prep {

// A Gaussian of standard deviation sigma_mm in world millimetres along every axis, so it is
// anisotropy-aware in voxels: on thick-slice CT it smooths fewer voxels across the slices than
// within them, and widens a one-voxel partial-volume ramp enough that trilinear interpolation
// and central differences no longer leave stair-steps across the slices. Separable, the kernel
// cut at 3 sigma, borders replicated, rounded back to whole HU. sigma_mm 0 returns the volume
// unchanged. Throws InputError for sigma_mm outside [0, 5].
Volume prefilter_volume(const Volume& volume, double sigma_mm, int threads = 0);

}  // namespace leapcast::prep
