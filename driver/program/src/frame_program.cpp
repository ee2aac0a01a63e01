#include "leapcast/program/frame_program.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace leapcast::program {

namespace {

int32_t q_signed(double x, int frac) {
  return int32_t(std::llround(std::ldexp(x, frac)));
}
uint32_t q_unsigned(double x, int frac) {
  return uint32_t(std::llround(std::ldexp(x, frac)));
}

uint32_t coefficient(double k, const char* name) {
  const double max = double((1 << hw::kLightCoefBits) - 1) / double(1 << hw::kLightCoefFracBits);
  if (!std::isfinite(k) || k < 0.0 || k > max) {
    throw InputError(std::string("lighting: ") + name + " must be in [0, " + std::to_string(max) +
                     "] for the fixed-point shading unit, got " + std::to_string(k));
  }
  return q_unsigned(k, hw::kLightCoefFracBits);
}

dp::ShadeMode shade_mode(Shading s) {
  switch (s) {
    case Shading::kDiffuse:
      return dp::ShadeMode::kDiffuse;
    case Shading::kPhong:
      return dp::ShadeMode::kPhong;
    case Shading::kNone:
      break;
  }
  return dp::ShadeMode::kNone;
}

dp::LeapMode leap_mode(LeapMode m) {
  switch (m) {
    case LeapMode::kLossless:
      return dp::LeapMode::kLossless;
    case LeapMode::kPaper:
      return dp::LeapMode::kPaper;
    case LeapMode::kPure:
      break;
    case LeapMode::kZbuffer:
      throw InputError("method 'zbuffer' is implemented by the software backend only");
  }
  return dp::LeapMode::kPure;
}

}  // namespace

FrameProgram compile_frame(const Volume& volume, const Camera& camera, int width, int height,
                           const Effects& effects, const Lighting& lighting, const LeapPlan& plan,
                           const dp::DatapathConfig& cfg) {
  cfg.validate();
  effects.validate();
  lighting.validate();
  const CameraBasis basis = camera_basis(camera);
  if (width < 1 || height < 1 || width > hw::kMaxImageDim || height > hw::kMaxImageDim) {
    throw InputError("image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " outside the device limit [1, " + std::to_string(hw::kMaxImageDim) + "]");
  }
  for (int a = 0; a < 3; ++a) {
    if (volume.dims[a] < 1 || volume.dims[a] > hw::kMaxDim) {
      throw InputError("volume: dimension " + std::to_string(volume.dims[a]) + " on axis " +
                       "xyz"[a] + " outside the device limit [1, " + std::to_string(hw::kMaxDim) +
                       "]");
    }
  }
  const glm::dvec3 sp = volume.spacing_mm;
  const double step = effects.step_mm;
  const double sp_max = std::max({sp.x, sp.y, sp.z});
  const double sp_min = std::min({sp.x, sp.y, sp.z});

  FrameProgram fp;
  fp.step_mm = step;
  fp.mean_spacing_mm = (sp.x + sp.y + sp.z) / 3.0;
  fp.mode = plan.mode;
  dp::FrameRegs& g = fp.regs;
  g.flags.shading = shade_mode(effects.shading);
  g.flags.gradient =
      effects.gradient == Gradient::kCell ? dp::GradMode::kCell : dp::GradMode::kCentral;
  g.flags.leap = leap_mode(plan.mode);
  g.flags.ert = effects.early_termination < 1.0;
  g.img_w = uint16_t(width);
  g.img_h = uint16_t(height);

  const glm::dvec3 eye = volume.index_of_world(camera.position);
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = volume.dims[a];
    if (!(std::fabs(eye[a]) < double(hw::kMaxEyeVoxels))) {
      throw InputError("camera: the eye is " + std::to_string(eye[a]) + " voxels from the volume " +
                       "origin on axis " + "xyz"[a] + "; the fixed-point eye register holds +-" +
                       std::to_string(hw::kMaxEyeVoxels));
    }
    g.eye[a] = q_signed(eye[a], hw::kEyeFracBits);
    const double step_idx = step / sp[a];
    if (step_idx > double(hw::kMaxIncVoxels)) {
      throw InputError("effects: a step of " + std::to_string(step) + " mm spans " +
                       std::to_string(step_idx) + " voxels on axis " + "xyz"[a] +
                       ", above the device limit of " + std::to_string(hw::kMaxIncVoxels));
    }
    g.step_idx[a] = q_unsigned(step_idx, hw::kIncFracBits);
    g.grad_scale[a] = q_unsigned(sp_min / sp[a], hw::kGradScaleFracBits);
  }

  // Orthographic origins: eye + mx*org_du + my*org_dv with org_du, org_dv the image plane's
  // half-pixel steps in index space (Q7.24).
  const double aspect = double(width) / double(height);
  const double half_px_mm = basis.half_height_mm / double(height);
  glm::dvec3 org_du(0.0), org_dv(0.0);
  if (basis.ortho) {
    for (int a = 0; a < 3; ++a) {
      const double du = half_px_mm * basis.right[a] / sp[a], dv = half_px_mm * basis.up[a] / sp[a];
      const double limit = double(hw::kMaxIncVoxels);
      if (!(std::fabs(du) < limit && std::fabs(dv) < limit)) {
        throw InputError("camera: a pixel of the " + std::to_string(2.0 * basis.half_height_mm) +
                         " mm orthographic view spans more than " +
                         std::to_string(2 * hw::kMaxIncVoxels) + " voxels on axis " + "xyz"[a] +
                         " (use more pixels or a smaller ortho_height_mm)");
      }
      g.org_du[a] = q_signed(du, hw::kIncFracBits);
      g.org_dv[a] = q_signed(dv, hw::kIncFracBits);
      org_du[a] = std::ldexp(double(g.org_du[a]), -hw::kIncFracBits);
      org_dv[a] = std::ldexp(double(g.org_dv[a]), -hw::kIncFracBits);
    }
  }
  // Every ray origin (the image corners bound them) within the eye register's range; the
  // longest ray: from an origin to the farthest corner of the support box.
  double far_mm = 0.0;
  for (int o = 0; o < 4; ++o) {
    const double mx = (o & 1 ? 1.0 : -1.0) * double(width - 1);
    const double my = (o & 2 ? 1.0 : -1.0) * double(height - 1);
    const glm::dvec3 origin = eye + mx * org_du + my * org_dv;
    for (int a = 0; a < 3; ++a) {
      if (!(std::fabs(origin[a]) < double(hw::kMaxEyeVoxels))) {
        throw InputError("camera: a corner of the orthographic view is " +
                         std::to_string(origin[a]) + " voxels from the volume origin on axis " +
                         "xyz"[a] + "; ray origins must lie within +-" +
                         std::to_string(hw::kMaxEyeVoxels));
      }
    }
    for (int c = 0; c < 8; ++c) {
      glm::dvec3 corner;
      for (int a = 0; a < 3; ++a) corner[a] = (c >> a) & 1 ? double(volume.dims[a]) : -1.0;
      far_mm = std::max(far_mm, glm::length((corner - origin) * sp));
    }
  }
  const double max_steps = double((1 << hw::kSampleIndexBits) - 2);
  if (far_mm / step > max_steps) {
    throw InputError("camera: rays would need " + std::to_string(far_mm / step) +
                     " steps to cross the volume; the device counts at most " +
                     std::to_string(int64_t(max_steps)) + " (move the camera closer or use a " +
                     "longer step)");
  }

  // Ray generator: D = s*(forward + mx*(t/H)*right + my*(t/H)*up), mx = 2px+1-W, my = H-2py-1
  // (t = 0 for orthographic rays: one direction). s keeps every component of D below 2^30 for
  // every pixel; the scale cancels in normalisation.
  const double c = basis.tan_half_fov / double(height);
  const double spread = 1.0 + basis.tan_half_fov * (aspect + 1.0);
  const double s = 0.999 / spread;
  for (int a = 0; a < 3; ++a) {
    g.dir_base[a] = q_signed(s * basis.forward[a], hw::kDirFracBits);
    g.dir_du[a] = q_signed(s * c * basis.right[a], hw::kDirFracBits);
    g.dir_dv[a] = q_signed(s * c * basis.up[a], hw::kDirFracBits);
  }

  // Lossless leap constants (docs/architecture.md, "Skip unit"). |D| >= s*2^30 (forward is
  // orthogonal to right and up), so normalising by floor(|D|) lengthens a step by at most a
  // factor 1 + 2/(s*2^30); rounding inc and step_idx adds at most 2^-22 * max spacing.
  const double step_eff = step * (1.0 + 2.0 / (s * std::ldexp(1.0, 30))) + std::ldexp(sp_max, -22);
  g.inv_step = uint32_t(std::floor(std::ldexp(1.0, hw::kInvStepFracBits) / step_eff));
  const double h = glm::length(sp);
  const double allowance =
      std::sqrt(3.0) * std::ldexp(sp_max, -cfg.pos_frac_bits) + std::ldexp(1.0, -10);
  const double margin_q = std::ceil((1.5 * h + allowance) * double(1 << hw::kDsFracBits));
  g.margin = uint32_t(std::min(margin_q, double((1 << hw::kDsBits) - 1)));

  g.ert_threshold =
      g.flags.ert ? uint32_t(std::ceil(std::ldexp(effects.early_termination, cfg.acc_frac_bits)))
                  : (uint32_t(1) << cfg.acc_frac_bits);
  g.ka = coefficient(lighting.ambient, "ambient");
  g.kd = coefficient(lighting.diffuse, "diffuse");
  g.ks = coefficient(lighting.specular, "specular");
  return fp;
}

}  // namespace leapcast::program
