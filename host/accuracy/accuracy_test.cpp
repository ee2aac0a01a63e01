#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "leapcast/accuracy/continuous.hpp"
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

TEST(Metrics, SsimAndRingMeasure) {
  Image a(64, 64), b(64, 64), c(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const uint8_t v = uint8_t(100 + 50 * std::sin(x * 0.3));
      for (int k = 0; k < 3; ++k) {
        a.pixel(x, y)[k] = v;
        b.pixel(x, y)[k] = uint8_t(v + 10);  // a uniform offset: outside the rings' band
        c.pixel(x, y)[k] = uint8_t(v + ((x / 3) % 2 ? 10 : 0));  // stripes 3 px wide: inside it
      }
    }
  EXPECT_DOUBLE_EQ(ssim(a, a), 1.0);
  EXPECT_LT(ssim(a, c), ssim(a, a));
  EXPECT_NEAR(ring_rms(a, a), 0.0, 1e-12);
  EXPECT_LT(ring_rms(a, b), 0.01);
  EXPECT_GT(ring_rms(a, c), 2.0);
  EXPECT_THROW(ssim(a, Image(2, 2)), InputError);
  const Image m = error_map(a, c);
  EXPECT_EQ(m.pixel(0, 0)[0], 0);
  EXPECT_GT(m.pixel(3, 0)[0], 0);
}

// A field that trilinear interpolation reproduces exactly (linear along z, constant across) gives
// the reference backend's image when sampled directly: same camera, TF, lighting, compositing.
TEST(Continuous, MatchesTheReferenceOnAFieldTrilinearReproduces) {
  auto v = std::make_shared<Volume>();
  v->dims = {24, 24, 40};
  v->spacing_mm = {0.7, 0.7, 1.0};
  v->hu.resize(v->voxel_count());
  const auto field = [](const glm::dvec3& w) { return -1000.0 + 60.0 * std::max(0.0, w.z - 12.0); };
  for (int z = 0; z < v->dims.z; ++z)
    for (int y = 0; y < v->dims.y; ++y)
      for (int x = 0; x < v->dims.x; ++x)
        v->hu[v->index(x, y, z)] = int16_t(field(v->world_of_index(glm::dvec3(x, y, z))));
  Camera cam;
  cam.position = {8.0, 8.0, 2.0};
  cam.look_at = {8.5, 8.2, 30.0};
  // Narrow enough that every ray meets the wall inside the grid: past its last voxels the
  // reference reads air, the continuous field does not.
  cam.fov_y_deg = 20;
  RendererOptions ro;
  ro.params["step_mm"] = "0.05";
  auto ref = make_renderer("reference", ro);
  ref->set_volume(v);
  ref->set_transfer_function(transfer_function_preset("wall"));
  Effects fx;
  fx.shading = Shading::kDiffuse;
  ref->set_effects(fx);
  const Frame r = ref->render(cam, 32, 32);
  ContinuousOptions co;
  co.step_mm = 0.05;
  const Image c = render_continuous(field, *v, cam, transfer_function_preset("wall"), Lighting{},
                                    fx, 32, 32, co);
  EXPECT_GT(psnr_rgb(r.image, c), 45.0);
  EXPECT_THROW(
      render_continuous({}, *v, cam, transfer_function_preset("wall"), Lighting{}, fx, 8, 8, co),
      InputError);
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

TEST(Plot, NoTwoSeriesBelowSeventyShareColourAndShape) {
  std::set<std::pair<int, int>> seen;
  for (int s = 0; s < 70; ++s) {
    const auto c = series_colour(s);
    EXPECT_TRUE(seen.insert({c[0] * 65536 + c[1] * 256 + c[2], series_marker(s)}).second) << s;
  }
}

TEST(Plot, LegendLabelsAndOutlinesAreDrawn) {
  PlotSpec spec;
  spec.width = 400;
  spec.height = 300;
  spec.legend = {"", "", "", "", "", "five"};
  spec.x_label = "ms";
  spec.y_label = "PSNR dB";
  spec.marker_shapes = true;
  const auto count = [](const Image& img, std::array<uint8_t, 3> c) {
    size_t n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* p = img.pixel(x, y);
        n += p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
      }
    return n;
  };
  PlotSpec plain;
  plain.width = spec.width;
  plain.height = spec.height;
  plain.marker_shapes = true;
  const Image bare = plot({{1.0, 10.0, 5}}, plain);
  const Image with = plot({{1.0, 10.0, 5}}, spec);
  // The point's marker and the legend's: twice the colour of one marker.
  EXPECT_EQ(count(with, series_colour(5)), 2 * count(bare, series_colour(5)));
  EXPECT_GT(count(with, {0, 0, 0}), count(bare, {0, 0, 0}));  // label text
  const Image ringed = plot({{1.0, 10.0, 5, true}}, plain);
  EXPECT_EQ(count(ringed, series_colour(5)), count(bare, series_colour(5)));
  EXPECT_GT(count(ringed, {0, 0, 0}), count(bare, {0, 0, 0}));
}

TEST(Plot, TextIsDrawnAcrossOrUp) {
  Image a(60, 60), b(60, 60);
  draw_plot_text(a, 2, 2, "Ab1", {9, 9, 9});
  draw_plot_text(b, 2, 50, "Ab1", {9, 9, 9}, 1, true);
  int ax = 0, ay = 0, bx = 0, by = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x) {
      if (a.pixel(x, y)[0] == 9) ax = std::max(ax, x), ay = std::max(ay, y);
      if (b.pixel(x, y)[0] == 9) bx = std::max(bx, x), by = std::max(by, y);
    }
  // A real font: advances grow with the text and the scale; capitals are about 7 pixels tall.
  EXPECT_GT(plot_text_width("Ab1"), plot_text_width("Ab"));
  EXPECT_GE(plot_text_width("Ab1"), 14);
  EXPECT_LE(plot_text_width("Ab1"), 24);
  EXPECT_NEAR(plot_text_width("Ab1", 2), 2 * plot_text_width("Ab1"), 3);
  EXPECT_GT(ax, 12);  // three glyphs side by side
  EXPECT_LE(ay, 10);
  EXPECT_LE(bx, 10);  // rotated: one glyph wide, three tall
  EXPECT_GT(by, 40);
  // Normal case: a lower-case letter is not its capital.
  Image upper(20, 20), lower(20, 20);
  draw_plot_text(upper, 2, 2, "A", {9, 9, 9});
  draw_plot_text(lower, 2, 2, "a", {9, 9, 9});
  EXPECT_FALSE(upper.rgba == lower.rgba);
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
    if ((st.knob == "default" || st.knob == "leap" || st.knob == "step" || st.knob == "ert") &&
        st.backend == "software")
      settings.push_back(st);
  }
  for (const Setting& st : default_settings()) {
    if (st.knob == "default" && st.backend == "exact") settings.push_back(st);
  }
  ASSERT_GE(settings.size(), 5u);
  StudyOptions o;
  o.size = 16;
  o.frames = 1;
  o.truth_step_mm = 0.05;
  const std::vector<Row> rows = run_study({s}, settings, o);
  std::set<std::string> truth_erts;
  size_t measured = 0;
  double pure = 0, leap = 0, coarse = 0, fine = 0;
  bool any_front = false;
  for (const Row& r : rows) {
    EXPECT_GT(r.psnr_db, 15.0) << r.knob << " " << r.value;
    if (r.backend == "reference") {
      // Early termination's own error: the truth with it against the truth without it.
      EXPECT_EQ(r.knob, "truth_ert");
      EXPECT_TRUE(std::isfinite(r.psnr_db));
      EXPECT_FALSE(r.pareto);
      truth_erts.insert(r.value);
      continue;
    }
    ++measured;
    any_front = any_front || r.pareto;
    ASSERT_FALSE(std::isnan(r.psnr_matched_db));
    if (r.early_termination >= 1.0) {
      EXPECT_EQ(r.psnr_matched_db, r.psnr_db) << r.knob << " " << r.value;
    } else if (r.early_termination <= 0.95 && (r.knob == "default" || r.knob == "ert")) {
      // At the default step, dropping 5 % or more of the light is most of the error.
      EXPECT_GT(r.psnr_matched_db, r.psnr_db) << r.knob << " " << r.value;
    }
    if (r.backend == "exact") {
      EXPECT_GT(r.psnr_vs_float_db, 30.0);  // fixed point alone is a small error
      continue;
    }
    EXPECT_TRUE(std::isnan(r.psnr_vs_float_db));
    if (r.knob == "default") leap = r.psnr_db;
    if (r.value == "pure") pure = r.psnr_db;
    if (r.knob == "step" && r.value == "1") coarse = r.psnr_db;
    if (r.knob == "step" && r.value == "0.0625") fine = r.psnr_db;
  }
  EXPECT_EQ(measured, settings.size());
  EXPECT_EQ(truth_erts, (std::set<std::string>{"0.8", "0.9", "0.95", "0.99", "0.999"}));
  EXPECT_EQ(pure, leap);  // lossless leaping changes nothing
  EXPECT_GT(fine, coarse);
  EXPECT_TRUE(any_front);
  EXPECT_NE(rows_csv(rows).find("slab,default,default,software,"), std::string::npos);
  EXPECT_EQ(pareto_plot(rows, "slab").width, 1000);
}

}  // namespace
}  // namespace leapcast::accuracy
