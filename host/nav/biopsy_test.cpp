// Electronic biopsy (Wan et al. 1999, section 3.4): at a fixed camera, only the TF changes and each
// ray starts at the previous frame's first non-transparent sample. The software backend stores,
// per pixel, the index of that sample; it reuses it only when the camera, size, step and volume
// are unchanged and the new TF keeps every value transparent that the old one did, so the skipped
// samples are transparent under both TFs and the image is the full render's, bit for bit.
#include <memory>

#include <gtest/gtest.h>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast {
namespace {

struct Setup {
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  Camera camera;
};

const Setup& colon() {
  static const Setup s = [] {
    prep::PhantomOptions po;
    po.kind = "colon";
    po.dims = {160, 160, 128};
    prep::Phantom p = prep::make_phantom(po);
    Setup s;
    s.camera = p.camera;
    auto v = std::make_shared<Volume>(std::move(p.volume));
    s.field = std::make_shared<DistanceField>(prep::prepare(*v).field);
    s.volume = v;
    return s;
  }();
  return s;
}

Frame render(const TransferFunction& first, const TransferFunction& second, bool reuse,
             Frame* before = nullptr) {
  const Setup& s = colon();
  auto r = make_renderer("software");
  r->set_volume(s.volume);
  r->set_distance_field(s.field);
  r->set_lighting(Lighting{});
  Effects fx;
  fx.biopsy_reuse = reuse;
  r->set_effects(fx);
  r->set_transfer_function(first);
  Frame a = r->render(s.camera, 96, 80);
  if (before) *before = a;
  r->set_transfer_function(second);
  return r->render(s.camera, 96, 80);
}

void expect_same_pixels(const Image& a, const Image& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  EXPECT_TRUE(a.rgba == b.rgba);
}

TEST(Biopsy, WallToBiopsyReusesAndMatchesAFullRender) {
  const TransferFunction wall = transfer_function_preset("wall");
  const TransferFunction biopsy = transfer_function_preset("biopsy");
  ASSERT_GE(biopsy.transparent_up_to(), wall.transparent_up_to());
  const Frame reused = render(wall, biopsy, true);
  const Frame full = render(biopsy, biopsy, false);
  EXPECT_EQ(reused.stats.counters.at("biopsy_reused"), 1.0);
  expect_same_pixels(reused.image, full.image);
  EXPECT_LT(reused.stats.iterations, full.stats.iterations);
}

TEST(Biopsy, TfShowingMoreVoxelsFallsBackToAFullRender) {
  const TransferFunction wall = transfer_function_preset("wall");
  // Visible from -800 HU: more voxels than the wall TF shows, so the stored starts are unsafe.
  const TransferFunction wider(
      {{-800, 0.9, 0.6, 0.5, 0.0}, {-750, 0.9, 0.6, 0.5, 0.3}, {200, 1.0, 0.9, 0.8, 0.9}}, "wider");
  ASSERT_LT(wider.transparent_up_to(), wall.transparent_up_to());
  const Frame after = render(wall, wider, true);
  const Frame full = render(wider, wider, false);
  EXPECT_EQ(after.stats.counters.at("biopsy_reused"), 0.0);
  expect_same_pixels(after.image, full.image);
}

}  // namespace
}  // namespace leapcast
