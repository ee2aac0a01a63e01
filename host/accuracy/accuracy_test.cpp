#include <gtest/gtest.h>

#include <cmath>

#include "leapcast/accuracy/metrics.hpp"
#include "leapcast/accuracy/plot.hpp"
#include "leapcast/accuracy/sweep.hpp"

namespace leapcast::accuracy {
namespace {

TEST(Metrics, CountsPixelsMoreThanOneLsbOff) {
  Image a(4, 1), b(4, 1);
  b.pixel(1, 0)[0] = 1;  // 1 LSB: not counted
  b.pixel(2, 0)[3] = 2;  // alpha 2 LSB: counted
  b.pixel(3, 0)[1] = 9;
  const ImageError e = compare(a, b);
  EXPECT_EQ(e.max_abs, 9);
  EXPECT_DOUBLE_EQ(e.pct_over_1lsb, 50.0);
  EXPECT_TRUE(std::isfinite(e.psnr_db));
  EXPECT_TRUE(std::isinf(compare(a, a).psnr_db));
  EXPECT_THROW(compare(a, Image(2, 2)), InputError);
}

TEST(Metrics, ParetoFrontKeepsOnlyUndominatedPoints) {
  // cost, error: (1,5) (2,3) (3,4) dominated by (2,3), (4,1), (4,2) dominated.
  const std::vector<double> cost{1, 2, 3, 4, 4}, err{5, 3, 4, 1, 2};
  EXPECT_EQ(pareto_front(cost, err), (std::vector<size_t>{0, 1, 3}));
}

TEST(Plot, DrawsPointsInTheirColourInsideTheAxes) {
  PlotSpec spec;
  spec.width = 200;
  spec.height = 150;
  const Image img = plot({{1.0, 10.0, 2}, {100.0, 50.0, 3}}, spec);
  ASSERT_EQ(img.width, 200);
  size_t coloured = 0;
  const auto c = series_colour(2);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      if (p[0] == c[0] && p[1] == c[1] && p[2] == c[2]) ++coloured;
      EXPECT_EQ(p[3], 255);
    }
  EXPECT_EQ(coloured, 49u);  // one 7x7 marker
}

TEST(Study, MeasuresSettingsAgainstTheTruth) {
  auto v = std::make_shared<Volume>();
  v->dims = {12, 12, 12};
  v->hu.assign(v->voxel_count(), -1000);
  for (int z = 8; z < 12; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 12; ++x) v->hu[v->index(x, y, z)] = int16_t(50 + 30 * y);
  StudyScene s;
  s.name = "slab";
  s.volume = v;
  s.camera.position = {5.5, 5.5, 1};
  s.camera.look_at = {5.6, 5.4, 10};
  std::vector<Setting> settings;
  for (const Setting& st : default_settings()) {
    if ((st.knob == "default" || st.knob == "leap" || st.knob == "step") &&
        st.backend == "software")
      settings.push_back(st);
  }
  ASSERT_GE(settings.size(), 4u);
  StudyOptions o;
  o.size = 16;
  o.frames = 1;
  o.truth_step_mm = 0.05;
  const std::vector<Row> rows = run_study({s}, settings, o);
  ASSERT_EQ(rows.size(), settings.size());
  double pure = 0, leap = 0, coarse = 0, fine = 0;
  bool any_front = false;
  for (const Row& r : rows) {
    EXPECT_GT(r.psnr_db, 15.0) << r.knob << " " << r.value;
    any_front = any_front || r.pareto;
    if (r.knob == "default") leap = r.psnr_db;
    if (r.value == "pure") pure = r.psnr_db;
    if (r.value == "1") coarse = r.psnr_db;
    if (r.value == "0.0625") fine = r.psnr_db;
  }
  EXPECT_EQ(pure, leap);  // lossless leaping changes nothing
  EXPECT_GT(fine, coarse);
  EXPECT_TRUE(any_front);
  EXPECT_NE(rows_csv(rows).find("slab,default,default,software,"), std::string::npos);
  EXPECT_EQ(pareto_plot(rows, "slab").width, 720);
}

}  // namespace
}  // namespace leapcast::accuracy
