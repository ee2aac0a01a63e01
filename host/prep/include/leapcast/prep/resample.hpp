// Prep-time resampling of thick-slice CT to a finer grid (docs/image-quality.md): like the
// prefilter, it changes only the volume, so every backend renders the resampled volume unchanged
// and the distance field is built from it.
#pragma once

#include "leapcast/volume.hpp"

namespace leapcast::prep {

// The grid resample_volume() gives: every axis coarser than spacing_mm gets the smallest number
// of samples whose spacing is at most spacing_mm over the same extent (first and last centres
// kept); finer or equal axes are kept as they are, so the volume is never downsampled.
glm::ivec3 resampled_dims(const Volume& volume, double spacing_mm);

// Separable Catmull-Rom (cubic, interpolating: where a new centre falls on an old one it keeps
// the old value exactly; it overshoots a step by at most 7.4 % of it, against the B-spline's
// prefilter ringing) along every axis resampled_dims() refines, borders replicated, rounded back
// to whole HU and clamped to the 12-bit range. The origin stays. spacing_mm 0 returns the volume
// unchanged. Throws InputError for spacing_mm outside {0} and [0.1, 5], or a result over the
// memory budget.
Volume resample_volume(const Volume& volume, double spacing_mm, int threads = 0);

}  // namespace leapcast::prep
