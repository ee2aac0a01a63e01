#include "leapcast/prep/resample.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "test_phantoms.hpp"

namespace leapcast::prep {
namespace {

Phantom small_pipe() {
  PhantomOptions o;
  o.kind = "pipe";
  o.dims = {96, 96, 48};
  o.scanner_psf_mm = glm::dvec3{0.0};
  return make_phantom(o);
}

TEST(Resample, OffAndFinerGridsAreTheIdentity) {
  const Phantom p = small_pipe();
  EXPECT_EQ(resample_volume(p.volume, 0.0).hu, p.volume.hu);
  // Every axis is already at 1 mm or finer: nothing to refine, never downsampled.
  const Volume same = resample_volume(p.volume, 1.0);
  EXPECT_EQ(same.dims, p.volume.dims);
  EXPECT_EQ(same.hu, p.volume.hu);
  EXPECT_THROW(resample_volume(p.volume, 0.05), InputError);
  EXPECT_THROW(resample_volume(p.volume, 6.0), InputError);
  EXPECT_THROW(resample_volume(p.volume, std::nan("")), InputError);
}

// 0.5 x 0.5 x 1.0 mm to 0.5 mm: only z is refined, the extent and origin stay, every old slice
// is a new even slice unchanged (the interpolant is interpolating), constants stay constant.
TEST(Resample, RefinesOnlyTheCoarseAxisAndKeepsTheOldSamples) {
  const Phantom p = small_pipe();
  const Volume r = resample_volume(p.volume, 0.5);
  EXPECT_EQ(r.dims, (glm::ivec3{96, 96, 95}));
  EXPECT_EQ(resampled_dims(p.volume, 0.5), r.dims);
  EXPECT_DOUBLE_EQ(r.spacing_mm.x, 0.5);
  EXPECT_DOUBLE_EQ(r.spacing_mm.z, 0.5);
  EXPECT_EQ(r.origin_mm, p.volume.origin_mm);
  size_t off = 0;
  for (int z = 0; z < p.volume.dims.z; ++z)
    for (int y = 0; y < 96; y += 5)
      for (int x = 0; x < 96; x += 3) off += r.at(x, y, 2 * z) != p.volume.at(x, y, z);
  EXPECT_EQ(off, 0u);
  Volume flat = p.volume;
  std::fill(flat.hu.begin(), flat.hu.end(), int16_t(40));
  const Volume rf = resample_volume(flat, 0.35);
  for (int16_t v : rf.hu) ASSERT_EQ(v, 40);
  // A non-divisor spacing keeps the extent: 47 mm at 0.7 mm is 68 intervals of 0.691 mm.
  const Volume odd = resample_volume(p.volume, 0.7);
  EXPECT_EQ(odd.dims.z, 69);
  EXPECT_NEAR((odd.dims.z - 1) * odd.spacing_mm.z, (p.volume.dims.z - 1) * 1.0, 1e-9);
}

Frame render(const std::shared_ptr<const Volume>& v, const std::shared_ptr<const DistanceField>& f,
             const Camera& cam, LeapMode mode, Gradient g) {
  Effects e;
  e.leap = mode;
  e.gradient = g;
  e.resample_mm = 0.5;
  return testing::render_software(v, f, cam, e, 64);
}

// docs/rendering-model.md, "Reconstruction options and the leap": the resampled volume is an
// ordinary volume with its own Ds, so the lossless leap equals pure byte for byte on it.
TEST(Resample, ResampledVolumeLeapEqualsPure) {
  const Phantom p = small_pipe();
  auto fine = std::make_shared<const Volume>(resample_volume(p.volume, 0.5));
  auto own = std::make_shared<const DistanceField>(prepare(*fine).field);
  for (Gradient g : {Gradient::kCentral, Gradient::kSobel}) {
    const Frame pure = render(fine, own, p.camera, LeapMode::kPure, g);
    const Frame leap = render(fine, own, p.camera, LeapMode::kLossless, g);
    EXPECT_EQ(leap.stats.leap_status, "valid");
    EXPECT_LT(leap.stats.iterations, pure.stats.iterations);
    EXPECT_TRUE(leap.image.rgba == pure.image.rgba);
  }
}

}  // namespace
}  // namespace leapcast::prep
