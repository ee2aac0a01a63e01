#include "leapcast/prep/prefilter.hpp"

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
  return make_phantom(o);
}

TEST(Prefilter, ZeroIsTheIdentityAndConstantsStayConstant) {
  const Phantom p = small_pipe();
  EXPECT_EQ(prefilter_volume(p.volume, 0.0).hu, p.volume.hu);
  Volume flat = p.volume;
  std::fill(flat.hu.begin(), flat.hu.end(), int16_t(40));
  EXPECT_EQ(prefilter_volume(flat, 0.7).hu, flat.hu);
  EXPECT_THROW(prefilter_volume(p.volume, -1.0), InputError);
  EXPECT_THROW(prefilter_volume(p.volume, 6.0), InputError);
  EXPECT_THROW(prefilter_volume(p.volume, std::nan("")), InputError);
}

TEST(Prefilter, SmoothsNoiseAndKeepsTheMean) {
  const Phantom p = small_pipe();
  const Volume f = prefilter_volume(p.volume, 0.5);
  ASSERT_EQ(f.hu.size(), p.volume.hu.size());
  // In open air far from the pipe the noise (sigma 15 HU) shrinks.
  double var_raw = 0.0, var_f = 0.0;
  int n = 0;
  for (int z = 10; z < 38; ++z)
    for (int x = 2; x < 8; ++x) {
      const double a = p.volume.at(x, 2, z) + 1000.0, b = f.at(x, 2, z) + 1000.0;
      var_raw += a * a;
      var_f += b * b;
      ++n;
    }
  EXPECT_LT(var_f / n, 0.3 * var_raw / n);
}

Frame render(const std::shared_ptr<const Volume>& v, const std::shared_ptr<const DistanceField>& f,
             const Camera& cam, LeapMode mode) {
  Effects e;
  e.leap = mode;
  e.prefilter_mm = 0.5;
  return testing::render_software(v, f, cam, e, 64);
}

// docs/rendering-model.md, "Reconstruction options and the leap": with Ds built from the
// filtered volume the leap is valid and equals pure byte for byte; with the unfiltered volume's
// Ds the field check decides, and the image is pure's either way.
TEST(Prefilter, PrefilteredVolumeLeapEqualsPure) {
  const Phantom p = small_pipe();
  auto filtered = std::make_shared<const Volume>(prefilter_volume(p.volume, 0.5));
  auto own = std::make_shared<const DistanceField>(prepare(*filtered).field);
  auto stale = std::make_shared<const DistanceField>(prepare(p.volume).field);
  const Frame pure = render(filtered, own, p.camera, LeapMode::kPure);
  const Frame leap = render(filtered, own, p.camera, LeapMode::kLossless);
  EXPECT_EQ(leap.stats.leap_status, "valid");
  EXPECT_LT(leap.stats.iterations, pure.stats.iterations);
  EXPECT_TRUE(leap.image.rgba == pure.image.rgba);
  const Frame old = render(filtered, stale, p.camera, LeapMode::kLossless);
  EXPECT_TRUE(old.image.rgba == pure.image.rgba) << old.stats.leap_status;
}

}  // namespace
}  // namespace leapcast::prep
