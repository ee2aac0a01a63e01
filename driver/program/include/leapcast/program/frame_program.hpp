// The per-frame register values: camera, ray generator, leap constants, lighting and flags in the
// datapath's fixed-point formats. exact and the hardware driver program the device from this.
#pragma once

#include "leapcast/camera.hpp"
#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"
#include "leapcast/lighting.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::program {

struct FrameProgram {
  dp::FrameRegs regs;
  double step_mm = 0.0;
  double mean_spacing_mm = 1.0;  // for FrameStats::empty_vox_sum
  LeapMode mode = LeapMode::kPure;

  // Distance from the eye to a sample at ray parameter t (Q.8 steps), in voxels of the mean
  // spacing.
  double empty_vox(uint32_t first_hit_t) const {
    return double(first_hit_t) / 256.0 * step_mm / mean_spacing_mm;
  }
};

// Throws InputError naming the limit for: an image size outside [1, max_image_dim], a volume
// dimension above max_dim, an eye farther than max_eye_voxels from the volume on an axis, a
// step longer than max_inc_voxels voxels on an axis, a ray longer than 2^sample_index_bits - 1
// steps, lighting coefficients outside [0, 15.99], and invalid cameras or effects.
FrameProgram compile_frame(const Volume& volume, const Camera& camera, int width, int height,
                           const Effects& effects, const Lighting& lighting, const LeapPlan& plan,
                           const dp::DatapathConfig& cfg);

}  // namespace leapcast::program
