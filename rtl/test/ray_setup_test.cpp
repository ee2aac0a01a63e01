// leapcast_ray_setup against ray_setup() of model/datapath. The unit reads the frame registers
// at several stages (they are stable for a frame), so each block of pixels shares one random set
// of frame registers and the pipeline drains between blocks.
#include <gtest/gtest.h>

#include <sstream>

#include "Vleapcast_ray_setup.h"
#include "Vleapcast_ray_setup_leapcast_ray_setup.h"
#include "harness.hpp"
#include "leapcast/dp/ray_setup.hpp"

namespace leapcast::rtl_test {
namespace {

using Top = Vleapcast_ray_setup;
using Unit = Vleapcast_ray_setup_leapcast_ray_setup;

dp::RaySetupIn random_frame(Rng& rng) {
  dp::RaySetupIn in;
  in.img_w = uint16_t(rng.edgy_range(1, hw::kMaxImageDim));
  in.img_h = uint16_t(rng.edgy_range(1, hw::kMaxImageDim));
  const int64_t eye_lim = int64_t(hw::kMaxEyeVoxels) << hw::kEyeFracBits;
  for (int a = 0; a < 3; ++a) {
    in.dims[a] = int32_t(rng.edgy_range(1, hw::kMaxDim));
    // Mostly inside or near the volume, sometimes anywhere the eye limit allows.
    in.eye[a] = int32_t(rng.chance(4) ? rng.edgy_range(-eye_lim, eye_lim)
                                      : rng.range(-8 << 16, int64_t(in.dims[a] + 8) << 16));
    // Generator vectors: the compiler keeps |D| <= 2^30; random words exercise the clamp, zero
    // components the axis-aligned rays.
    auto dir = [&](int64_t lim) {
      return int32_t(rng.chance(6)   ? 0
                     : rng.chance(5) ? int64_t(int32_t(rng.bits(32)))
                                     : rng.edgy_range(-lim, lim));
    };
    in.dir_base[a] = dir(int64_t(1) << 30);
    in.dir_du[a] = dir(int64_t(1) << 20);
    in.dir_dv[a] = dir(int64_t(1) << 20);
    // Origin steps (Q7.24 per half pixel): up to a few voxels, sometimes any 32-bit word, whose
    // products with the pixel offsets need the unit's widest origin.
    in.org_du[a] = dir(int64_t(4) << 24);
    in.org_dv[a] = dir(int64_t(4) << 24);
    in.step_idx[a] = uint32_t(rng.chance(8) ? rng.edgy(31) : rng.range(1, int64_t(4) << 24));
  }
  // A third of the frames orthographic (parallel rays, the origin moves), a third perspective
  // (every ray from the eye), the rest both at once, which ray_setup() defines as well.
  if (rng.chance(3)) {
    in.dir_du = {0, 0, 0};
    in.dir_dv = {0, 0, 0};
  } else if (rng.chance(2)) {
    in.org_du = {0, 0, 0};
    in.org_dv = {0, 0, 0};
  }
  return in;
}

TEST(RtlRaySetup, MatchesDatapath) {
  Rng rng(test_seed());
  Sim<Top> sim;
  const int latency = Unit::LATENCY;
  ASSERT_EQ(latency, hw::kRaySetupCycles);
  const uint64_t blocks = vector_count(2'000'000) / 2000 + 1;
  const dp::DatapathConfig cfg{};
  uint64_t checked = 0, valid = 0;
  for (uint64_t b = 0; b < blocks && !HasFailure(); ++b) {
    const dp::RaySetupIn frame = random_frame(rng);
    const uint32_t pixels = uint32_t(frame.img_w) * frame.img_h;
    auto gen = [&](uint64_t) {
      dp::RaySetupIn in = frame;
      const uint32_t k = rng.chance(8) ? (rng.chance(2) ? 0u : pixels - 1u)
                                       : uint32_t(rng.range(0, int64_t(pixels) - 1));
      in.px = uint16_t(k % frame.img_w);
      in.py = uint16_t(k / frame.img_w);
      return in;
    };
    auto drive = [&](Top& m, const dp::RaySetupIn& in) {
      m.pix_i = uint32_t(in.py) * in.img_w + in.px;
      m.img_w_i = in.img_w;
      m.img_h_i = in.img_h;
      for (unsigned a = 0; a < 3; ++a) {
        put_el(m.dims_i, a, 32, uint32_t(in.dims[a]));
        put_el(m.eye_i, a, 32, uint32_t(in.eye[a]));
        put_el(m.dir_base_i, a, 32, uint32_t(in.dir_base[a]));
        put_el(m.dir_du_i, a, 32, uint32_t(in.dir_du[a]));
        put_el(m.dir_dv_i, a, 32, uint32_t(in.dir_dv[a]));
        put_el(m.org_du_i, a, 32, uint32_t(in.org_du[a]));
        put_el(m.org_dv_i, a, 32, uint32_t(in.org_dv[a]));
        put_el(m.step_idx_i, a, 32, in.step_idx[a]);
      }
    };
    auto check = [&](Top& m, const dp::RaySetupIn& in) {
      const dp::RayState ref = dp::ray_setup(in, cfg);
      std::ostringstream why;
      if (bool(m.ray_valid_o) != ref.valid) why << "valid " << int(m.ray_valid_o);
      for (unsigned a = 0; a < 3; ++a) {
        if (int64_t(get_el(m.origin_o, a, 64)) != ref.origin[a]) why << " origin" << a;
        if (int32_t(get_el(m.inc_o, a, 32)) != ref.inc[a]) why << " inc" << a;
        if (int32_t(get_el(m.light_o, a, 32)) != ref.light[a]) why << " light" << a;
      }
      if (ref.valid && (m.i_begin_o != ref.i_begin || m.i_end_o != ref.i_end)) {
        why << " range [" << m.i_begin_o << ", " << m.i_end_o << "] vs [" << ref.i_begin << ", "
            << ref.i_end << "]";
      }
      if (ref.valid) ++valid;
      return why.str();
    };
    checked += stream(
        sim, 2000, latency, gen, drive, [](Top& m, bool v) { m.valid_i = v; },
        [](Top& m) { return bool(m.valid_o); }, check);
  }
  std::printf("[ vectors  ] %llu rays, %llu with a non-empty range\n", (unsigned long long)checked,
              (unsigned long long)valid);
  // The range comparison must have been exercised. With a third of the frames orthographic and
  // their origins anywhere, about a tenth of the rays meet the volume (9.5 to 13.7 % over 25
  // seeds), so a floor of a tenth failed one seed in six: the floor is a twenty-fifth.
  EXPECT_GT(valid, checked / 25);
}

}  // namespace
}  // namespace leapcast::rtl_test
