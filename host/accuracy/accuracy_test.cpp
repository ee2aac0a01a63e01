#include <gtest/gtest.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "leapcast/accuracy/continuous.hpp"
#include "leapcast/accuracy/fields.hpp"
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

// Every interpolant passes through the voxel values at the centres (the B-spline through its
// prefilter), reads air outside, and the rendering model's central gradient of a linear field is
// its slope.
TEST(Fields, InterpolantsPassThroughTheVoxelsAndReadAirOutside) {
  auto v = std::make_shared<Volume>();
  v->dims = {9, 8, 7};
  v->spacing_mm = {0.7, 0.7, 1.0};
  v->origin_mm = {1.0, -2.0, 3.0};
  v->hu.resize(v->voxel_count());
  for (size_t i = 0; i < v->hu.size(); ++i) v->hu[i] = int16_t(int(i * 7919 % 2000) - 1000);
  for (Interpolant in :
       {Interpolant::kTrilinear, Interpolant::kCatmullRom, Interpolant::kBSpline}) {
    const HuField f = voxel_field(v, in);
    for (int z = 0; z < v->dims.z; ++z)
      for (int y = 0; y < v->dims.y; ++y)
        for (int x = 0; x < v->dims.x; ++x)
          ASSERT_NEAR(f(v->world_of_index(glm::dvec3(x, y, z))), v->at(x, y, z), 0.01)
              << int(in) << " at " << x << "," << y << "," << z;
    EXPECT_NEAR(f(v->world_of_index(glm::dvec3(-6.0, 3.0, 3.0))), Volume::kMinHu, 1e-6);
  }
  const HuField linear = [](const glm::dvec3& w) { return 3.0 * w.x - 2.0 * w.z; };
  const glm::dvec3 g = central_gradient(linear, v->spacing_mm)({2.0, 1.0, 5.0});
  EXPECT_NEAR(g.x, 3.0, 1e-9);
  EXPECT_NEAR(g.y, 0.0, 1e-9);
  EXPECT_NEAR(g.z, -2.0, 1e-9);
}

// The lazily voxelised finer grid holds the object's whole-HU values at its own lattice points,
// which include the coarse grid's centres, and interpolates a linear object exactly between them.
TEST(Fields, FineGridHoldsTheObjectAtItsLatticePoints) {
  Volume grid;
  grid.dims = {10, 10, 10};
  grid.spacing_mm = {0.7, 0.7, 1.0};
  const HuField object = [](const glm::dvec3& w) { return -500.0 + 40.0 * w.x + 25.0 * w.z; };
  for (int factor : {1, 2, 4}) {
    const FineGrid fg = fine_grid_field(object, grid, factor);
    EXPECT_DOUBLE_EQ(fg.spacing_mm.x, 0.7 / factor);
    for (const glm::dvec3 ijk : {glm::dvec3(0, 0, 0), glm::dvec3(3, 4, 5), glm::dvec3(9, 9, 9)}) {
      const glm::dvec3 w = grid.world_of_index(ijk);
      EXPECT_NEAR(fg.value(w), std::round(object(w)), 1e-9) << factor;
    }
    // Between lattice points: the linear object to within the rounding to whole HU.
    const glm::dvec3 w{2.345, 3.21, 4.567};
    EXPECT_NEAR(fg.value(w), object(w), 0.5) << factor;
  }
  EXPECT_THROW(fine_grid_field(object, grid, 0), InputError);
}

// The hit a ray records is where its opacity first reaches one half: on a slab that is opaque
// from z = 12 mm (and clear before), every ray's depth is that plane's distance along it.
TEST(Continuous, RecordsWhereEachRaysOpacityReachesAHalf) {
  Volume grid;
  grid.dims = {24, 24, 40};
  grid.spacing_mm = {0.7, 0.7, 1.0};
  const HuField field = [](const glm::dvec3& w) { return w.z < 12.0 ? -1000.0 : 2000.0; };
  Camera cam;
  cam.position = {8.0, 8.0, 2.0};
  cam.look_at = {8.0, 8.0, 30.0};
  cam.fov_y_deg = 20;
  std::vector<RayHit> hits;
  ContinuousOptions co;
  co.step_mm = 0.05;
  co.hits = &hits;
  co.gradient = [](const glm::dvec3&) { return glm::dvec3(0.0, 0.0, 1.0); };
  Effects fx;
  render_continuous(field, grid, cam, transfer_function_preset("wall"), Lighting{}, fx, 8, 8, co);
  ASSERT_EQ(hits.size(), 64u);
  const CameraBasis basis = camera_basis(cam);
  for (int py = 0; py < 8; ++py)
    for (int px = 0; px < 8; ++px) {
      const RayHit& h = hits[size_t(py) * 8 + px];
      ASSERT_TRUE(h.hit);
      const PixelRay ray = pixel_ray(basis, px, py, 8, 8);
      EXPECT_NEAR(h.depth_mm, (12.0 - ray.origin.z) / ray.dir.z, co.step_mm + 1e-9);
      EXPECT_DOUBLE_EQ(h.gradient.z, 1.0);
    }
}

// A segment of constant value is the post-classified sample: the TF's colour and its opacity
// corrected for the step.
TEST(Preintegration, AConstantSegmentIsThePostClassifiedSample) {
  const TransferFunction tf = transfer_function_preset("wall");
  for (double v : {-700.0, -500.0, -400.0, 0.0, 500.0}) {
    const SegmentColour s = preintegrate_segment(tf, v, v, 0.25);
    const TfPoint p = tf.evaluate(v);
    const double a = p.alpha >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - p.alpha, 0.25);
    EXPECT_NEAR(s.alpha, a, 1e-12) << v;
    if (a > 0.0) {
      EXPECT_NEAR(s.r, p.r, 1e-12);
      EXPECT_NEAR(s.g, p.g, 1e-12);
      EXPECT_NEAR(s.b, p.b, 1e-12);
    }
  }
}

// Where the per-mm opacity is constant over the value range, the segment's opacity does not
// depend on how the value runs along it; where it is a band narrower than the value change
// between the samples, both samples are transparent but the segment is not (the band a
// post-classified ray steps over), and its opacity is the band's share of the segment.
TEST(Preintegration, IntegratesTheTransferFunctionAlongTheSegment) {
  const TransferFunction flat({{-2000, 0.2, 0.4, 0.6, 0.3}, {3071, 0.2, 0.4, 0.6, 0.3}});
  for (auto [f, b] : {std::pair{-1000.0, 1000.0}, {1000.0, -1000.0}, {5.0, 6.5}}) {
    const SegmentColour s = preintegrate_segment(flat, f, b, 0.25);
    EXPECT_NEAR(s.alpha, 1.0 - std::pow(0.7, 0.25), 1e-12);
    // Half of it is reached where 1 - 0.7^(0.25 u) = alpha / 2 (to a sub-step).
    const double u = std::log(1.0 - 0.5 * s.alpha) / std::log(0.7) / 0.25;
    EXPECT_NEAR(s.half_at, u, 1.0 / std::ceil(std::abs(b - f))) << f;
  }
  // Opacity 0.5 per mm from 100 to 120 HU (ramps of 1 HU on either side).
  const TransferFunction band(
      {{99, 1, 1, 1, 0.0}, {100, 1, 1, 1, 0.5}, {120, 1, 1, 1, 0.5}, {121, 1, 1, 1, 0.0}});
  EXPECT_EQ(band.evaluate(-1000).alpha, 0.0);
  EXPECT_EQ(band.evaluate(1000).alpha, 0.0);
  const double share = 21.0 / 2000.0;  // the band's width over the segment's value change
  const double expect = 1.0 - std::pow(0.5, 0.25 * share);
  for (auto [f, b] : {std::pair{-1000.0, 1000.0}, {1000.0, -1000.0}}) {
    const double a = preintegrate_segment(band, f, b, 0.25).alpha;
    EXPECT_GT(a, 0.0);
    EXPECT_NEAR(a, expect, 0.05 * expect);
  }
  EXPECT_EQ(preintegrate_segment(band, -1000.0, 99.0, 0.25).alpha, 0.0);
  EXPECT_EQ(max_alpha_between(band, -1000.0, 99.0), 0.0);
  EXPECT_EQ(max_alpha_between(band, 1000.0, -1000.0), 0.5);
  EXPECT_EQ(max_alpha_between(band, 110.0, 110.0), 0.5);
}

// Front to back: a segment running from a red opaque value into a blue one is red.
TEST(Preintegration, TheFrontOfAnOpaqueSegmentHidesItsBack) {
  const TransferFunction tf({{0, 1, 0, 0, 1.0}, {1000, 0, 0, 1, 1.0}});
  const SegmentColour s = preintegrate_segment(tf, 0.0, 1000.0, 0.25);
  EXPECT_DOUBLE_EQ(s.alpha, 1.0);
  EXPECT_GT(s.r, 0.99);
  const SegmentColour t = preintegrate_segment(tf, 1000.0, 0.0, 0.25);
  EXPECT_GT(t.b, 0.99);
}

TEST(Metrics, ParetoFrontKeepsOnlyUndominatedPoints) {
  // cost, error: (1,5) (2,3) (3,4) dominated by (2,3), (4,1), (4,2) dominated.
  const std::vector<double> cost{1, 2, 3, 4, 4}, err{5, 3, 4, 1, 2};
  EXPECT_EQ(pareto_front(cost, err), (std::vector<size_t>{0, 1, 3}));
}

// Pixels within `tol` of colour c in every channel (PLplot anti-aliases edges).
size_t count_colour(const Image& img, std::array<uint8_t, 3> c, int tol = 8) {
  size_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && std::abs(int(p[k]) - int(c[k])) <= tol;
      n += near;
    }
  return n;
}

// Pixels that are not white: axes, text and markers.
size_t count_ink(const Image& img) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < img.rgba.size(); i += 4) {
    n += img.rgba[i] < 250 || img.rgba[i + 1] < 250 || img.rgba[i + 2] < 250;
  }
  return n;
}

TEST(Plot, DrawsPointsInTheirColourOnAnOpaqueWhitePage) {
  PlotSpec spec;
  spec.width = 320;
  spec.height = 240;
  const Image img = plot({{1.0, 10.0, 2}, {100.0, 50.0, 3}}, spec);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  for (size_t i = 3; i < img.rgba.size(); i += 4) ASSERT_EQ(img.rgba[i], 255);
  EXPECT_EQ(img.pixel(0, 0)[0], 255);  // the margin is white
  EXPECT_GT(count_colour(img, series_colour(2)), 10u);
  EXPECT_GT(count_colour(img, series_colour(3)), 10u);
  EXPECT_EQ(count_colour(img, series_colour(4)), 0u);
  // Not blank, and mostly page: axes, ticks and two markers.
  EXPECT_GT(count_ink(img), 300u);
  EXPECT_LT(count_ink(img), size_t(img.width) * size_t(img.height) / 4);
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
  spec.width = 480;
  spec.height = 320;
  spec.legend = {"", "", "", "", "", "five"};
  spec.x_label = "ms";
  spec.y_label = "PSNR dB";
  spec.title = "A title in normal case";
  spec.marker_shapes = true;
  PlotSpec plain;
  plain.width = spec.width;
  plain.height = spec.height;
  plain.marker_shapes = true;
  const Image bare = plot({{1.0, 10.0, 5}}, plain);
  const Image with = plot({{1.0, 10.0, 5}}, spec);
  // The point's marker and the legend's: about twice the colour of one marker.
  const size_t one = count_colour(bare, series_colour(5)),
               two = count_colour(with, series_colour(5));
  EXPECT_GT(one, 10u);
  EXPECT_GT(two, one + one / 2);
  EXPECT_GT(count_ink(with), count_ink(bare) + 200);  // label and title text
  const Image ringed = plot({{1.0, 10.0, 5, true}}, plain);
  EXPECT_GT(count_colour(ringed, {0, 0, 0}, 40), count_colour(bare, {0, 0, 0}, 40));
}

TEST(Plot, TextIsSetInNormalCase) {
  PlotSpec upper, lower;
  upper.title = "PARETO";
  lower.title = "pareto";
  const Image u = plot({{1.0, 10.0, 0}}, upper), l = plot({{1.0, 10.0, 0}}, lower);
  EXPECT_FALSE(u.rgba == l.rgba);
  EXPECT_GT(count_ink(u), count_ink(l));  // capitals are larger than lower-case letters
}

TEST(Plot, PageDrawsWithPlplot) {
  PlotPage page(200, 100);
  EXPECT_GT(page.width_mm(), page.height_mm());
  page.pls().vpor(0, 1, 0, 1);
  page.pls().wind(0, 1, 0, 1);
  page.markers({0.5}, {0.5}, 1, {200, 0, 0});
  const Image img = page.finish();
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 100);
  EXPECT_THROW(PlotPage(0, 100), std::invalid_argument);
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
