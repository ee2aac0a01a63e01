#include "reading_panels.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace leapcast::app {
namespace {

Volume tube() {
  Volume v;
  v.dims = {40, 30, 20};
  v.spacing_mm = {1.0, 1.0, 2.0};
  v.hu.resize(v.voxel_count());
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x) {
        const bool air = (x - 20) * (x - 20) + (y - 15) * (y - 15) < 64;
        v.hu[v.index(x, y, z)] = int16_t(air ? -1000 : 40);
      }
  return v;
}

TEST(ReadingPanels, TheRampMovesAndKeepsTheTfsShape) {
  const TransferFunction wall = transfer_function_preset("wall");
  const TfRamp r = ramp_of(wall);
  EXPECT_EQ(wall.transparent_up_to(), int(r.threshold_hu - 0.5 * r.width_hu));
  const TransferFunction moved = with_ramp(wall, {r.threshold_hu + 100.0, r.width_hu * 2.0});
  const TfRamp m = ramp_of(moved);
  EXPECT_DOUBLE_EQ(m.threshold_hu, r.threshold_hu + 100.0);
  EXPECT_DOUBLE_EQ(m.width_hu, r.width_hu * 2.0);
  EXPECT_NO_THROW(moved.validate());
  EXPECT_EQ(moved.points().size(), wall.points().size());
  EXPECT_EQ(moved.name(), "wall (edited)");
  // Above the ramp the TF is the same, shifted by the ramp end's move.
  const double shift = (m.threshold_hu + 0.5 * m.width_hu) - (r.threshold_hu + 0.5 * r.width_hu);
  EXPECT_DOUBLE_EQ(moved.evaluate(300.0 + shift).alpha, wall.evaluate(300.0).alpha);
  EXPECT_EQ(moved.transparent_up_to(), int(m.threshold_hu - 0.5 * m.width_hu));
  // A zero width is kept at one HU so the points stay strictly increasing.
  EXPECT_NO_THROW(with_ramp(wall, {-500.0, 0.0}).validate());
  EXPECT_THROW(ramp_of(transfer_function_preset("air-opaque")), InputError);
}

TEST(ReadingPanels, HistogramCountsEveryVoxel) {
  const Volume v = tube();
  const HuHistogram h = hu_histogram(v);
  uint64_t total = 0;
  for (uint64_t c : h.counts) total += c;
  EXPECT_EQ(total, v.voxel_count());
  size_t air = 0;
  for (int16_t hu : v.hu) air += hu == -1000;
  EXPECT_EQ(h.counts[size_t((-1000 - h.lo_hu) / h.bin_hu())], air);
}

TEST(ReadingPanels, SliceClicksMapBackToTheirPointAndShowTheCamera) {
  const Volume v = tube();
  Camera cam;
  cam.position = {20.0, 15.0, 20.0};
  cam.look_at = {20.0, 15.0, 30.0};
  cam.up = {0.0, 1.0, 0.0};
  const Rect r{10, 20, 120, 100};
  for (SliceAxis a : {SliceAxis::kAxial, SliceAxis::kCoronal, SliceAxis::kSagittal}) {
    const glm::dvec3 p = slice_point(r, v, a, cam, r.x + 60, r.y + 50);
    EXPECT_TRUE(
        v.contains(int(std::lround(p.x)), int(std::lround(p.y)), int(std::lround(p.z / 2.0))));
    Image img(160, 140);
    draw_slice(img, r, v, a, cam);
    // The camera's dot (yellow) is drawn where slice_point says the camera is.
    int yellow = 0;
    for (int y = r.y; y < r.y + r.h; ++y)
      for (int x = r.x; x < r.x + r.w; ++x) {
        const uint8_t* q = img.pixel(x, y);
        yellow += q[0] == 0xff && q[1] == 0xe0 && q[2] == 0x40;
      }
    EXPECT_GE(yellow, 20);
    EXPECT_EQ(img.pixel(0, 0)[3], 0) << "drawn outside its panel";
  }
}

TEST(ReadingPanels, AClickGoesToTheNearestPointWithClearance) {
  const Volume v = tube();
  DistanceField f;
  f.dims = v.dims;
  f.spacing_mm = v.spacing_mm;
  f.ds_mm.assign(v.voxel_count(), 0.0f);
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x) {
        const double r = std::hypot(x - 20.0, y - 15.0);
        if (r < 8.0) f.ds_mm[v.index(x, y, z)] = float(8.0 - r);
      }
  glm::dvec3 p;
  // A click in the wall lands inside the lumen, at least the clearance from the wall.
  ASSERT_TRUE(nearest_clear_point(f, v.origin_mm, {20.0, 26.0, 10.0}, 2.0, 20.0, &p));
  EXPECT_GE(8.0 - std::hypot(p.x - 20.0, p.y - 15.0), 2.0);
  EXPECT_LE(std::abs(p.x - 20.0), 1.0);
  EXPECT_FALSE(nearest_clear_point(f, v.origin_mm, {20.0, 15.0, 10.0}, 9.0, 20.0, &p));
}

TEST(ReadingPanels, TheTfPanelDrawsTheCurveAndTheThreshold) {
  const Volume v = tube();
  Image img(300, 90);
  const Rect r{0, 0, 300, 90};
  const TransferFunction wall = transfer_function_preset("wall");
  const HuHistogram h = hu_histogram(v);
  draw_tf_panel(img, r, h, wall);
  const int tx = int((ramp_of(wall).threshold_hu - h.lo_hu) / tf_panel_hu_per_px(r, h));
  EXPECT_NEAR(tf_panel_hu(r, h, tx), ramp_of(wall).threshold_hu, tf_panel_hu_per_px(r, h));
  int cyan = 0, curve = 0;
  for (int y = 0; y < r.h; ++y) {
    cyan += img.pixel(tx, y)[0] == 0x40 && img.pixel(tx, y)[2] == 0xff;
    for (int x = 0; x < r.w; ++x) curve += img.pixel(x, y)[0] == 0xff && img.pixel(x, y)[1] == 0xe0;
  }
  EXPECT_GT(cyan, 30);
  EXPECT_GT(curve, r.w / 2);
}

}  // namespace
}  // namespace leapcast::app
