#include "software_renderer.hpp"

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <hwy/targets.h>
#include <glm/geometric.hpp>

#include "leap_packet.hpp"
#include "leapcast/grid_cache.hpp"
#include "leapcast/volume.hpp"
#include "packet_walk.hpp"
#include "test_volumes.hpp"

namespace leapcast::software {
namespace {

const testing::Scene& tube() {
  static const testing::Scene scene = testing::make_tube();
  return scene;
}

glm::dvec3 extent_mm(const Volume& v) {
  return glm::dvec3(v.dims - glm::ivec3(1)) * v.spacing_mm;
}

struct Rendered {
  Frame frame;
  std::vector<uint32_t> iterations;
};

Rendered render(const Camera& cam, const Effects& fx, int w = 40, int h = 32,
                const TransferFunction& tf = transfer_function_preset("wall"),
                const RendererOptions& opts = {}) {
  SoftwareRenderer r(opts);
  r.set_volume(tube().volume);
  r.set_distance_field(tube().field);
  r.set_transfer_function(tf);
  r.set_effects(fx);
  Rendered out;
  out.frame = r.render_with_iterations(cam, w, h, &out.iterations);
  return out;
}

Effects with_mode(Effects fx, LeapMode m) {
  fx.leap = m;
  return fx;
}

// Leap must reproduce pure exactly: pixels, the non-transparent samples, where each ray stops
// (pure's samples are exactly leap's samples plus the positions its leaps passed over), and per
// ray no more iterations. Returns the pure and leap total iterations.
std::pair<uint64_t, uint64_t> expect_lossless(
    const Camera& cam, const Effects& fx,
    const TransferFunction& tf = transfer_function_preset("wall")) {
  const Rendered pure = render(cam, with_mode(fx, LeapMode::kPure), 40, 32, tf);
  const Rendered leap = render(cam, with_mode(fx, LeapMode::kLossless), 40, 32, tf);
  EXPECT_EQ(pure.frame.stats.method, "pure");
  EXPECT_EQ(leap.frame.stats.method, "leap");
  EXPECT_EQ(leap.frame.stats.leap_status, "valid");
  EXPECT_TRUE(pure.frame.image.rgba == leap.frame.image.rgba) << "images differ";
  EXPECT_EQ(pure.frame.stats.samples,
            leap.frame.stats.samples + uint64_t(leap.frame.stats.counters.at("skipped_samples")));
  EXPECT_EQ(pure.frame.stats.shaded, leap.frame.stats.shaded);
  EXPECT_EQ(pure.frame.stats.rays_hit, leap.frame.stats.rays_hit);
  EXPECT_EQ(pure.frame.stats.terminated_early, leap.frame.stats.terminated_early);
  EXPECT_EQ(pure.frame.stats.empty_vox_sum, leap.frame.stats.empty_vox_sum);
  EXPECT_EQ(pure.frame.stats.counters.at("nonfinite_pixels"), 0.0);
  EXPECT_EQ(leap.frame.stats.counters.at("nonfinite_pixels"), 0.0);
  size_t worse = 0;
  for (size_t i = 0; i < pure.iterations.size(); ++i) {
    if (leap.iterations[i] > pure.iterations[i]) ++worse;
  }
  EXPECT_EQ(worse, 0u) << "rays where leap took more iterations than pure";
  return {pure.frame.stats.iterations, leap.frame.stats.iterations};
}

// Cameras in the lumen: random positions and directions, grazing views along the wall, and views
// parallel to the wall at the distance where each leap is barely one step.
std::vector<Camera> lumen_poses(uint32_t seed, int random_count) {
  const testing::Scene& s = tube();
  const double zlen = extent_mm(*s.volume).z;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto at = [&](double r, double phi, double z) {
    return glm::dvec3(s.axis_mm.x + r * std::cos(phi), s.axis_mm.y + r * std::sin(phi), z);
  };
  std::vector<Camera> cams;
  for (int k = 0; k < random_count; ++k) {
    Camera c;
    c.position =
        at((s.radius_mm - 1.5) * std::sqrt(u(rng)), 6.283 * u(rng), 5 + (zlen - 10) * u(rng));
    const double theta = std::acos(2 * u(rng) - 1), phi = 6.283 * u(rng);
    const glm::dvec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                       std::cos(theta));
    c.look_at = c.position + d;
    c.up = std::fabs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    c.fov_y_deg = 40 + 60 * u(rng);
    cams.push_back(c);
  }
  const double h = glm::length(s.volume->spacing_mm);
  const double step = Effects{}.step_mm;
  // Wall distances: grazing (within the margin), and just above one step beyond the margin.
  for (double gap : {0.6, 1.5 * h + 0.3 * step, 1.5 * h + 1.05 * step, 1.5 * h + 1.9 * step}) {
    for (double phi : {0.3, 2.0}) {
      Camera c;
      c.position = at(s.radius_mm - gap, phi, 8.0 + 10 * u(rng));
      const glm::dvec3 radial(std::cos(phi), std::sin(phi), 0.0);
      c.look_at = c.position + glm::dvec3(0, 0, 1) + 0.01 * u(rng) * radial;
      c.up = radial;
      c.fov_y_deg = 30;
      cams.push_back(c);
    }
  }
  return cams;
}

TEST(SoftwareRenderer, LeapEqualsPureFromRandomLumenPoses) {
  const uint32_t seed = 20240611;
  uint64_t pure_it = 0, leap_it = 0;
  const auto cams = lumen_poses(seed, 16);
  ASSERT_GE(cams.size(), 20u);
  for (size_t k = 0; k < cams.size(); ++k) {
    SCOPED_TRACE("seed " + std::to_string(seed) + " pose " + std::to_string(k));
    const auto [p, l] = expect_lossless(cams[k], Effects{});
    pure_it += p;
    leap_it += l;
  }
  EXPECT_LT(leap_it * 2, pure_it) << "leaping should save most of the empty-space iterations";
}

TEST(SoftwareRenderer, LeapEqualsPureForEveryEffectCombination) {
  const uint32_t seed = 777;
  const auto cams = lumen_poses(seed, 3);
  for (Shading sh : {Shading::kNone, Shading::kDiffuse, Shading::kPhong}) {
    for (Gradient g : {Gradient::kCentral, Gradient::kCell, Gradient::kSobel}) {
      for (double ert : {0.9, 1.0}) {
        Effects fx;
        fx.shading = sh;
        fx.gradient = g;
        fx.early_termination = ert;
        for (size_t k = 0; k < cams.size(); ++k) {
          SCOPED_TRACE("seed " + std::to_string(seed) + " pose " + std::to_string(k) + " " +
                       to_string(sh) + " " + to_string(g) + " ert " + std::to_string(ert));
          expect_lossless(cams[k], fx);
        }
      }
    }
  }
}

// The Sobel lanes replace only the differences: the value lane and so every classification is
// the same as with central differences, while the shading changes (and stays close to it).
TEST(SoftwareRenderer, SobelGradientChangesOnlyTheShading) {
  const testing::Scene& s = tube();
  const Camera cam = lumen_poses(5, 1).front();
  RendererOptions ro;
  ro.threads = 2;
  auto r = make_renderer("software", ro);
  r->set_volume(s.volume);
  r->set_distance_field(s.field);
  Effects central, sobel;
  sobel.gradient = Gradient::kSobel;
  Effects unshaded = central;
  unshaded.shading = Shading::kNone;
  Effects unshaded_sobel = sobel;
  unshaded_sobel.shading = Shading::kNone;
  r->set_effects(unshaded);
  const Frame a = r->render(cam, 48, 48);
  r->set_effects(unshaded_sobel);
  const Frame b = r->render(cam, 48, 48);
  EXPECT_TRUE(a.image.rgba == b.image.rgba);
  EXPECT_EQ(a.stats.samples, b.stats.samples);
  r->set_effects(central);
  const Frame c = r->render(cam, 48, 48);
  r->set_effects(sobel);
  const Frame d = r->render(cam, 48, 48);
  EXPECT_FALSE(c.image.rgba == d.image.rgba);
  EXPECT_GT(psnr_rgb(c.image, d.image), 25.0);
  // Back to central: the records are rebuilt and the image is the first one again.
  r->set_effects(central);
  EXPECT_TRUE(r->render(cam, 48, 48).image.rgba == c.image.rgba);
  // The reference backend's Sobel is the same gradient in double precision.
  auto ref = make_renderer("reference", ro);
  ref->set_volume(s.volume);
  ref->set_effects(sobel);
  const Frame t = ref->render(cam, 48, 48);
  ref->set_effects(central);
  const Frame tc = ref->render(cam, 48, 48);
  EXPECT_GT(psnr_rgb(t.image, d.image), psnr_rgb(tc.image, d.image));
}

TEST(SoftwareRenderer, TinyAndHugeStepsStayLossless) {
  const auto cams = lumen_poses(99, 2);
  for (double step : {0.02, 1.7, 6.0}) {
    Effects fx;
    fx.step_mm = step;
    for (const Camera& c : cams) {
      SCOPED_TRACE("step " + std::to_string(step));
      expect_lossless(c, fx);
    }
  }
}

TEST(SoftwareRenderer, HardCamerasGiveFiniteLosslessImages) {
  const testing::Scene& s = tube();
  const Volume& v = *s.volume;
  const glm::dvec3 ext = extent_mm(v);
  std::vector<Camera> cams;
  // Axis-aligned rays: an odd image has a centre column and row whose direction is exactly an axis.
  Camera axial;
  axial.position = {s.axis_mm.x, s.axis_mm.y, 2.0};
  axial.look_at = axial.position + glm::dvec3(0, 0, 1);
  cams.push_back(axial);
  Camera sideways = axial;
  sideways.position.z = ext.z * 0.5;
  sideways.look_at = sideways.position + glm::dvec3(1, 0, 0);
  cams.push_back(sideways);
  // Exactly on a voxel centre and on a cell corner, edge and face midpoint.
  for (glm::dvec3 off :
       {glm::dvec3(0), glm::dvec3(0.5), glm::dvec3(0.5, 0, 0), glm::dvec3(0.5, 0.5, 0)}) {
    Camera c = axial;
    c.position = (glm::dvec3(32, 32, 40) + off) * v.spacing_mm;
    c.look_at = c.position + glm::dvec3(0.3, -0.2, 1.0);
    cams.push_back(c);
  }
  // On the volume boundary, outside the volume, inside the wall.
  Camera boundary = axial;
  boundary.position.z = 0.0;
  cams.push_back(boundary);
  Camera outside;
  outside.position = {ext.x * 0.5, ext.y * 0.5, -40.0};
  outside.look_at = {ext.x * 0.5, ext.y * 0.5, 10.0};
  cams.push_back(outside);
  Camera far_out;
  far_out.position = {-300.0, 200.0, -500.0};
  far_out.look_at = ext * 0.5;
  far_out.fov_y_deg = 10;
  cams.push_back(far_out);
  Camera in_wall;
  in_wall.position = {s.axis_mm.x + s.radius_mm + 2.0, s.axis_mm.y, ext.z * 0.5};
  in_wall.look_at = in_wall.position + glm::dvec3(-1, 0, 0.2);
  cams.push_back(in_wall);
  for (size_t k = 0; k < cams.size(); ++k) {
    SCOPED_TRACE("camera " + std::to_string(k));
    for (double ert : {0.95, 1.0}) {
      Effects fx;
      fx.early_termination = ert;
      const Rendered pure = render(cams[k], with_mode(fx, LeapMode::kPure), 41, 31);
      const Rendered leap = render(cams[k], with_mode(fx, LeapMode::kLossless), 41, 31);
      const Rendered paper = render(cams[k], with_mode(fx, LeapMode::kPaper), 41, 31);
      EXPECT_EQ(pure.frame.image.rgba, leap.frame.image.rgba);
      EXPECT_EQ(pure.frame.stats.shaded, leap.frame.stats.shaded);
      EXPECT_EQ(
          pure.frame.stats.samples,
          leap.frame.stats.samples + uint64_t(leap.frame.stats.counters.at("skipped_samples")));
      for (const Rendered* r : {&pure, &leap, &paper}) {
        EXPECT_EQ(r->frame.stats.counters.at("nonfinite_pixels"), 0.0);
        EXPECT_TRUE(std::isfinite(r->frame.stats.empty_vox_sum));
      }
    }
  }
}

TEST(SoftwareRenderer, OpaqueAirFallsBackToPure) {
  const Camera cam = lumen_poses(5, 1)[0];
  const TransferFunction air = transfer_function_preset("air-opaque");
  const Rendered pure = render(cam, with_mode(Effects{}, LeapMode::kPure), 40, 32, air);
  const Rendered leap = render(cam, Effects{}, 40, 32, air);
  EXPECT_EQ(leap.frame.stats.leap_status, "fallback-pure");
  EXPECT_EQ(leap.frame.stats.method, "pure");
  EXPECT_EQ(leap.frame.stats.leaps, 0u);
  EXPECT_EQ(pure.frame.image.rgba, leap.frame.image.rgba);
  EXPECT_EQ(pure.frame.stats.iterations, leap.frame.stats.iterations);
}

TEST(SoftwareRenderer, RebuildPolicyKeepsLeapingLosslessly) {
  // This ramp starts below the lumen's partial-volume values, so the lumen field is invalid.
  const TransferFunction tf(
      {{-950, 0.9, 0.6, 0.5, 0.0}, {-500, 0.9, 0.6, 0.5, 0.8}, {3071, 1.0, 1.0, 1.0, 1.0}});
  ASSERT_LT(tf.transparent_up_to(), tube().field->lumen_max_hu);
  Effects fx;
  fx.invalid_leap = InvalidLeapPolicy::kRebuild;
  for (const Camera& cam : lumen_poses(31, 4)) {
    const Rendered pure = render(cam, with_mode(fx, LeapMode::kPure), 40, 32, tf);
    const Rendered leap = render(cam, fx, 40, 32, tf);
    EXPECT_EQ(leap.frame.stats.leap_status, "rebuilt");
    EXPECT_EQ(leap.frame.stats.method, "leap");
    EXPECT_GT(leap.frame.stats.leaps, 0u);
    EXPECT_EQ(pure.frame.image.rgba, leap.frame.image.rgba);
    EXPECT_EQ(pure.frame.stats.samples,
              leap.frame.stats.samples + uint64_t(leap.frame.stats.counters.at("skipped_samples")));
    EXPECT_EQ(pure.frame.stats.shaded, leap.frame.stats.shaded);
  }
}

TEST(SoftwareRenderer, NoFieldRendersPure) {
  SoftwareRenderer r({});
  r.set_volume(tube().volume);
  const Frame f = r.render(lumen_poses(3, 1)[0], 16, 16);
  EXPECT_EQ(f.stats.method, "pure");
  EXPECT_EQ(f.stats.leap_status, "fallback-pure");
}

TEST(SoftwareRenderer, ThreadCountAndPartitionDoNotChangeTheFrame) {
  for (const Camera& cam : lumen_poses(8, 3)) {
    const Rendered one = render(cam, Effects{}, 67, 45, transfer_function_preset("wall"), {1, {}});
    const Rendered two = render(cam, Effects{}, 67, 45, transfer_function_preset("wall"), {2, {}});
    const Rendered inter = render(cam, Effects{}, 67, 45, transfer_function_preset("wall"),
                                  {2, {{"partition", "interleaved"}, {"interleave", "3x2"}}});
    const Rendered tiles =
        render(cam, Effects{}, 67, 45, transfer_function_preset("wall"), {2, {{"tile", "32x8"}}});
    for (const Rendered* o : {&two, &inter, &tiles}) {
      EXPECT_EQ(one.frame.image.rgba, o->frame.image.rgba);
      EXPECT_EQ(one.iterations, o->iterations);
      EXPECT_EQ(one.frame.stats.iterations, o->frame.stats.iterations);
      EXPECT_EQ(one.frame.stats.samples, o->frame.stats.samples);
      EXPECT_EQ(one.frame.stats.shaded, o->frame.stats.shaded);
      EXPECT_EQ(one.frame.stats.leaps, o->frame.stats.leaps);
      EXPECT_EQ(one.frame.stats.rays_hit, o->frame.stats.rays_hit);
    }
    // Same tasks in the same order: the floating-point sum is reproduced exactly.
    EXPECT_EQ(one.frame.stats.empty_vox_sum, two.frame.stats.empty_vox_sum);
    EXPECT_EQ(one.frame.stats.rays, 67u * 45u);
  }
}

// The same frame, pixel for pixel and count for count, with whole rays in SIMD lanes, only the
// leap trips there, or one ray at a time, and with pure's occupancy test or plain sampling.
void expect_same_frame(const Rendered& a, const Rendered& b) {
  EXPECT_TRUE(a.frame.image.rgba == b.frame.image.rgba) << "images differ";
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.frame.stats.iterations, b.frame.stats.iterations);
  EXPECT_EQ(a.frame.stats.samples, b.frame.stats.samples);
  EXPECT_EQ(a.frame.stats.shaded, b.frame.stats.shaded);
  EXPECT_EQ(a.frame.stats.leaps, b.frame.stats.leaps);
  EXPECT_EQ(a.frame.stats.rays_hit, b.frame.stats.rays_hit);
  EXPECT_EQ(a.frame.stats.terminated_early, b.frame.stats.terminated_early);
  EXPECT_EQ(a.frame.stats.empty_vox_sum, b.frame.stats.empty_vox_sum);
  EXPECT_EQ(a.frame.stats.counters.at("skipped_samples"),
            b.frame.stats.counters.at("skipped_samples"));
  EXPECT_EQ(a.frame.stats.counters.at("ds_leaps"), b.frame.stats.counters.at("ds_leaps"));
}

TEST(SoftwareRenderer, LeapPacketsAndPlainSamplingDoNotChangeTheFrame) {
  const TransferFunction tf = transfer_function_preset("wall");
  const RendererOptions scalar{1, {{"packets", "off"}}}, leap_only{1, {{"packets", "leap"}}},
      plain{1, {{"occupancy", "off"}}};
  const auto cams = lumen_poses(31, 14);
  ASSERT_GE(cams.size(), 20u);
  for (size_t k = 0; k < cams.size(); ++k) {
    SCOPED_TRACE("pose " + std::to_string(k));
    Effects fx;
    fx.shading = k % 3 == 0 ? Shading::kNone : (k % 3 == 1 ? Shading::kDiffuse : Shading::kPhong);
    fx.early_termination = k % 2 ? 0.95 : 1.0;
    // The cell gradient reads the corners its own way: the whole-ray lanes leave it to the
    // scalar sampling (after the leap trips in lanes) unless nothing is shaded.
    if (k % 4 == 3) fx.gradient = Gradient::kCell;
    const bool walks = fx.gradient == Gradient::kCentral || fx.shading == Shading::kNone;
    const Rendered packed = render(cams[k], fx, 37, 29, tf, {1, {}});
    EXPECT_EQ(packed.frame.stats.counters.at("leap_packets"), 1.0);
    EXPECT_EQ(packed.frame.stats.counters.at("walk_packets"), walks ? 1.0 : 0.0);
    const Rendered leaps = render(cams[k], fx, 37, 29, tf, leap_only);
    EXPECT_EQ(leaps.frame.stats.counters.at("leap_packets"), 1.0);
    EXPECT_EQ(leaps.frame.stats.counters.at("walk_packets"), 0.0);
    const Rendered single = render(cams[k], fx, 37, 29, tf, scalar);
    EXPECT_EQ(single.frame.stats.counters.at("leap_packets"), 0.0);
    EXPECT_EQ(single.frame.stats.counters.at("walk_packets"), 0.0);
    expect_same_frame(packed, single);
    expect_same_frame(leaps, single);
    const Rendered pure = render(cams[k], with_mode(fx, LeapMode::kPure), 37, 29, tf, {1, {}});
    EXPECT_EQ(pure.frame.stats.counters.at("walk_packets"), walks ? 1.0 : 0.0);
    const Rendered pure_scalar =
        render(cams[k], with_mode(fx, LeapMode::kPure), 37, 29, tf, scalar);
    EXPECT_EQ(pure_scalar.frame.stats.counters.at("walk_packets"), 0.0);
    expect_same_frame(pure, pure_scalar);
    const Rendered pure_plain = render(cams[k], with_mode(fx, LeapMode::kPure), 37, 29, tf, plain);
    EXPECT_EQ(pure_plain.frame.stats.counters.at("walk_packets"), 0.0);
    EXPECT_EQ(pure_plain.frame.stats.counters.at("occupancy_test"), 0.0);
    expect_same_frame(pure, pure_plain);
    EXPECT_TRUE(pure.frame.image.rgba == packed.frame.image.rgba) << "leap differs from pure";
  }
  // A lumen wider than the cell distance's cap: 38 mm of 0.4 mm cells across, so even along the
  // diagonals the axis is more than 64 cells from the wall. Rays across the lumen then start
  // with leaps that Ds makes longer than the capped cell distance can, on the packet path too.
  const testing::Scene wide = testing::make_tube({{210, 210, 100}, {0.4, 0.4, 1.0}, 38.0});
  const glm::dvec3 across[3] = {{1, 0.1, 0.05}, {-1, 0.3, -0.1}, {0.2, 1, 0.02}};
  for (int view = 0; view < 3; ++view) {
    SCOPED_TRACE("wide tube view " + std::to_string(view));
    Camera c;
    c.position = glm::dvec3(wide.axis_mm.x, wide.axis_mm.y, 50.0);
    c.look_at = c.position + across[view];
    c.up = glm::dvec3(0, 0, 1);
    c.fov_y_deg = 30 + 20 * view;
    Rendered out[4];
    const RendererOptions opts[4] = {{1, {}}, scalar, leap_only, {1, {}}};
    for (int m = 0; m < 4; ++m) {
      SoftwareRenderer r(opts[m]);
      r.set_volume(wide.volume);
      r.set_distance_field(wide.field);
      r.set_transfer_function(tf);
      r.set_effects(with_mode(Effects{}, m == 3 ? LeapMode::kPure : LeapMode::kLossless));
      out[m].frame = r.render_with_iterations(c, 33, 27, &out[m].iterations);
    }
    expect_same_frame(out[0], out[1]);
    expect_same_frame(out[2], out[1]);
    EXPECT_TRUE(out[0].frame.image.rgba == out[3].frame.image.rgba) << "leap differs from pure";
    EXPECT_GT(out[0].frame.stats.counters.at("ds_leaps"), 0.0);
  }
  EXPECT_THROW(SoftwareRenderer({0, {{"packets", "maybe"}}}), InputError);
  EXPECT_THROW(SoftwareRenderer({0, {{"occupancy", "2"}}}), InputError);
}

// Runs body once for each SIMD target that the kernels were compiled for and this CPU has, with
// the dispatcher held to it, and returns how many ran. This file may know targets (the scalar one)
// that the kernels, built for x86-64-v2, were not compiled for; the dispatcher would pick another,
// already covered.
template <class Body>
int for_each_kernel_target(Body&& body) {
  int tested = 0;
  for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    if (std::string(leap_packet_target()) != hwy::TargetName(target)) continue;
    ++tested;
    SCOPED_TRACE(hwy::TargetName(target));
    body();
  }
  hwy::SetSupportedTargetsForTest(0);
  return tested;
}

// The SIMD ray set-up takes each ray's screen coordinates from per-column and per-row tables
// (detail::screen_x, screen_y); every ray must be the one computed from its pixel directly, the
// way make_ray does and ray_directions did before the tables: the same doubles and floats, bit
// for bit, for several cameras and image shapes.
TEST(SoftwareRenderer, RayDirectionsFromScreenTablesAreThePixelsRays) {
  const Volume& vol = *tube().volume;
  auto cams = lumen_poses(23, 4);
  cams.resize(6);
  const int sizes[3][2] = {{37, 29}, {64, 64}, {129, 17}};
  size_t rays = 0;
  const int tested = for_each_kernel_target([&] {
    for (size_t c = 0; c < cams.size(); ++c) {
      for (const auto& size : sizes) {
        const int w = size[0], h = size[1];
        SCOPED_TRACE("camera " + std::to_string(c) + ", " + std::to_string(w) + "x" +
                     std::to_string(h));
        const CameraBasis basis = camera_basis(cams[c]);
        const double aspect = double(w) / double(h);
        const glm::dvec3 inv_spacing = 1.0 / vol.spacing_mm;
        const glm::dvec3 eye = vol.index_of_world(cams[c].position) + glm::dvec3(kPad);
        RaySetup rs;
        FrameConstants f;
        for (int a = 0; a < 3; ++a) {
          rs.forward[a] = basis.forward[a];
          rs.right[a] = basis.right[a];
          rs.up[a] = basis.up[a];
          rs.inv_spacing[a] = inv_spacing[a];
          rs.eye[a] = float(eye[a]);
          rs.lo[a] = f.lo[a] = float(kPad - 1);
          rs.hi[a] = f.hi[a] = float(vol.dims[a] + kPad);
        }
        std::vector<double> col(static_cast<size_t>(w)), row(static_cast<size_t>(h));
        for (int x = 0; x < w; ++x)
          col[size_t(x)] = detail::screen_x(x, w, basis.tan_half_fov, aspect);
        for (int y = 0; y < h; ++y) row[size_t(y)] = detail::screen_y(y, h, basis.tan_half_fov);
        WalkBatch b;
        alignas(64) double sx[kWalkBatch] = {}, sy[kWalkBatch] = {};
        alignas(64) double tmin[kWalkBatch], tmax[kWalkBatch];
        alignas(64) int32_t settled[kWalkBatch];
        int px[kWalkBatch], py[kWalkBatch];
        for (int first = 0; first < w * h; first += kWalkBatch) {
          b.n = std::min(kWalkBatch, w * h - first);
          for (int k = 0; k < b.n; ++k) {
            px[k] = (first + k) % w;
            py[k] = (first + k) / w;
            sx[k] = col[size_t(px[k])];
            sy[k] = row[size_t(py[k])];
          }
          ray_directions(rs, sx, sy, b.n, b, tmin, tmax, settled);
          for (int k = 0; k < b.n; ++k) {
            // The pixel's ray as written before the tables existed.
            const double dsx = (2.0 * (px[k] + 0.5) / w - 1.0) * basis.tan_half_fov * aspect;
            const double dsy = (1.0 - 2.0 * (py[k] + 0.5) / h) * basis.tan_half_fov;
            const glm::dvec3 dw =
                glm::normalize(basis.forward + dsx * basis.right + dsy * basis.up);
            const glm::dvec3 di = dw * inv_spacing;
            Ray r;
            double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
            bool miss = false;
            for (int a = 0; a < 3; ++a) {
              r.d[a] = float(di[a]);
              const double e = rs.eye[a], d = r.d[a];
              if (d == 0.0) {
                miss = miss || !(e > f.lo[a] && e < f.hi[a]);
                continue;
              }
              const double inv = 1.0 / d;
              double u1 = (f.lo[a] - e) * inv, u2 = (f.hi[a] - e) * inv;
              if (u1 > u2) std::swap(u1, u2);
              t0 = std::max(t0, u1);
              t1 = std::min(t1, u2);
            }
            float inv[3];
            detail::inv_axis_advance(f, r, inv);
            const float got_d[3] = {b.dx[k], b.dy[k], b.dz[k]};
            const float got_w[3] = {b.wx[k], b.wy[k], b.wz[k]};
            const float got_inv[3] = {b.inv_x[k], b.inv_y[k], b.inv_z[k]};
            for (int a = 0; a < 3; ++a) {
              ASSERT_EQ(std::bit_cast<uint32_t>(got_d[a]), std::bit_cast<uint32_t>(r.d[a]))
                  << px[k] << "," << py[k] << " axis " << a;
              ASSERT_EQ(std::bit_cast<uint32_t>(got_w[a]), std::bit_cast<uint32_t>(float(dw[a])))
                  << px[k] << "," << py[k] << " axis " << a;
              ASSERT_EQ(std::bit_cast<uint32_t>(got_inv[a]), std::bit_cast<uint32_t>(inv[a]))
                  << px[k] << "," << py[k] << " axis " << a;
            }
            if (!miss) {
              ASSERT_EQ(std::bit_cast<uint64_t>(tmin[k]), std::bit_cast<uint64_t>(t0));
              ASSERT_EQ(std::bit_cast<uint64_t>(tmax[k]), std::bit_cast<uint64_t>(t1));
            } else {
              ASSERT_GT(tmin[k], tmax[k]);
            }
            ++rays;
          }
        }
      }
    }
  });
  EXPECT_GE(tested, 1);
  EXPECT_EQ(rays, size_t(tested) * 6u * (37 * 29 + 64 * 64 + 129 * 17));
}

// The SIMD kernels are compiled for several instruction sets and the CPU picks one; each one this
// CPU can run must give the scalar walker's frame, not only the best.
TEST(SoftwareRenderer, EverySimdTargetGivesTheScalarFrame) {
  const TransferFunction tf = transfer_function_preset("wall");
  const RendererOptions scalar{1, {{"packets", "off"}}}, leap_only{1, {{"packets", "leap"}}};
  const auto cams = lumen_poses(7, 3);
  std::vector<Effects> effects(2);
  effects[0].shading = Shading::kNone;
  effects[0].early_termination = 1.0;
  effects[1].shading = Shading::kPhong;
  effects[1].early_termination = 0.95;
  std::vector<Rendered> expected;
  for (const Camera& cam : cams) {
    for (const Effects& fx : effects) {
      for (LeapMode m : {LeapMode::kLossless, LeapMode::kPure}) {
        expected.push_back(render(cam, with_mode(fx, m), 37, 29, tf, scalar));
      }
    }
  }
  const int tested = for_each_kernel_target([&] {
    size_t e = 0;
    for (const Camera& cam : cams) {
      for (const Effects& fx : effects) {
        for (LeapMode m : {LeapMode::kLossless, LeapMode::kPure}) {
          const Rendered walked = render(cam, with_mode(fx, m), 37, 29, tf, {1, {}});
          EXPECT_EQ(walked.frame.stats.counters.at("walk_packets"), 1.0);
          expect_same_frame(walked, expected[e]);
          if (m == LeapMode::kLossless) {
            expect_same_frame(render(cam, with_mode(fx, m), 37, 29, tf, leap_only), expected[e]);
          }
          ++e;
        }
      }
    }
  });
  EXPECT_GE(tested, 1);
}

// The memory order of the padded grids is only where values live: every brick size gives the
// row order's frame and counts, for every method, on the SIMD walk, the scalar walker (several
// rays per thread) and the leap trips in lanes.
TEST(SoftwareRenderer, BrickLayoutGivesTheRowFrame) {
  const TransferFunction tf = transfer_function_preset("wall");
  const auto cams = lumen_poses(5, 3);
  int frames = 0;
  for (size_t k = 0; k < cams.size(); ++k) {
    SCOPED_TRACE("pose " + std::to_string(k));
    Effects fx;
    fx.shading = k % 2 ? Shading::kPhong : Shading::kNone;
    fx.early_termination = k % 3 ? 0.95 : 1.0;
    if (k % 4 == 3) fx.gradient = Gradient::kCell;
    for (LeapMode m :
         {LeapMode::kLossless, LeapMode::kPure, LeapMode::kPaper, LeapMode::kZbuffer}) {
      for (const char* lanes : {"1", "4"}) {
        const Rendered want =
            render(cams[k], with_mode(fx, m), 37, 29, tf, {1, {{"lanes", lanes}}});
        for (const char* brick : {"2", "8", "32"}) {
          SCOPED_TRACE(std::string("brick ") + brick + " lanes " + lanes);
          const Rendered got =
              render(cams[k], with_mode(fx, m), 37, 29, tf,
                     {1, {{"layout", "bricks"}, {"brick", brick}, {"lanes", lanes}}});
          expect_same_frame(got, want);
          ++frames;
        }
      }
    }
    const Rendered leap_trips =
        render(cams[k], fx, 37, 29, tf, {1, {{"layout", "bricks"}, {"packets", "leap"}}});
    expect_same_frame(leap_trips, render(cams[k], fx, 37, 29, tf, {1, {{"packets", "leap"}}}));
  }
  EXPECT_EQ(frames, int(cams.size()) * 4 * 2 * 3);
  // Leaps that Ds lengthens past the capped cell distance read Ds at the nearest voxel.
  const testing::Scene wide = testing::make_tube({{210, 210, 100}, {0.4, 0.4, 1.0}, 38.0});
  Camera c;
  c.position = glm::dvec3(wide.axis_mm.x, wide.axis_mm.y, 50.0);
  c.look_at = c.position + glm::dvec3(1, 0.1, 0.05);
  c.up = glm::dvec3(0, 0, 1);
  Rendered out[2];
  for (int b = 0; b < 2; ++b) {
    SoftwareRenderer r(b ? RendererOptions{1, {{"layout", "bricks"}}} : RendererOptions{1, {}});
    r.set_volume(wide.volume);
    r.set_distance_field(wide.field);
    r.set_transfer_function(tf);
    out[b].frame = r.render_with_iterations(c, 33, 27, &out[b].iterations);
  }
  expect_same_frame(out[1], out[0]);
  EXPECT_GT(out[1].frame.stats.counters.at("ds_leaps"), 0.0);
  EXPECT_THROW(SoftwareRenderer({0, {{"layout", "morton"}}}), InputError);
  EXPECT_THROW(SoftwareRenderer({0, {{"layout", "bricks"}, {"brick", "6"}}}), InputError);
  EXPECT_THROW(SoftwareRenderer({0, {{"brick", "8"}}}), InputError);
}

TEST(SoftwareRenderer, PaperLeapIsFasterAndClose) {
  uint64_t lossless_it = 0, paper_it = 0;
  for (const Camera& cam : lumen_poses(12, 4)) {
    const Rendered pure = render(cam, with_mode(Effects{}, LeapMode::kPure));
    const Rendered lossless = render(cam, Effects{});
    const Rendered paper = render(cam, with_mode(Effects{}, LeapMode::kPaper));
    EXPECT_EQ(paper.frame.stats.method, "paper");
    EXPECT_EQ(paper.frame.stats.leap_status, "unchecked");
    EXPECT_GT(psnr_rgb(pure.frame.image, paper.frame.image), 25.0);
    lossless_it += lossless.frame.stats.iterations;
    paper_it += paper.frame.stats.iterations;
  }
  EXPECT_LT(paper_it, lossless_it);
}

TEST(SoftwareRenderer, BiopsyReuseStartsAtThePreviousHitLosslessly) {
  const Camera cam = lumen_poses(21, 1)[0];
  Effects fx;
  fx.biopsy_reuse = true;
  SoftwareRenderer r({});
  r.set_volume(tube().volume);
  r.set_distance_field(tube().field);
  r.set_effects(fx);
  r.set_transfer_function(transfer_function_preset("wall"));
  const Frame first = r.render(cam, 40, 32);
  EXPECT_EQ(first.stats.counters.at("biopsy_reused"), 0.0);
  r.set_transfer_function(transfer_function_preset("biopsy"));
  const Frame second = r.render(cam, 40, 32);
  EXPECT_EQ(second.stats.counters.at("biopsy_reused"), 1.0);
  const Rendered fresh = render(cam, Effects{}, 40, 32, transfer_function_preset("biopsy"));
  EXPECT_EQ(second.image.rgba, fresh.frame.image.rgba);
  EXPECT_EQ(second.stats.shaded, fresh.frame.stats.shaded);
  EXPECT_LT(second.stats.iterations, fresh.frame.stats.iterations);
  // A TF that makes more values visible cannot reuse the old start points.
  r.set_transfer_function(transfer_function_preset("air-opaque"));
  EXPECT_EQ(r.render(cam, 40, 32).stats.counters.at("biopsy_reused"), 0.0);
  // Nor can a moved camera.
  r.set_transfer_function(transfer_function_preset("wall"));
  Camera moved = cam;
  moved.position.z += 0.5;
  EXPECT_EQ(r.render(moved, 40, 32).stats.counters.at("biopsy_reused"), 0.0);
}

// An interactive edit: one renderer, the opacity threshold swept and then ramps of several widths,
// each edit's first frame (the one that builds the cell distance) and a second one checked
// against pure byte for byte, with the brick bound and with the exact cell distance.
TEST(SoftwareRenderer, EveryFrameOfATfEditSequenceEqualsPure) {
  std::vector<TransferFunction> edits;
  for (int t = -650; t <= 250; t += 150) {
    edits.push_back(TransferFunction({{double(t), 0.9, 0.6, 0.5, 0.0},
                                      {double(t + 100), 0.9, 0.6, 0.5, 0.8},
                                      {3071, 1, 1, 1, 1}}));
  }
  for (double width : {20.0, 400.0, 60.0}) {
    edits.push_back(TransferFunction(
        {{-300, 0.9, 0.6, 0.5, 0.0}, {-300 + width, 0.9, 0.6, 0.5, 0.3}, {3071, 1, 1, 1, 1}}));
  }
  const auto cams = lumen_poses(41, 2);
  for (const char* mode : {"bricks", "exact"}) {
    SCOPED_TRACE(mode);
    SoftwareRenderer leap({1, {{"cell_distance", mode}}});
    SoftwareRenderer pure({1, {}});
    Effects pure_fx;
    pure_fx.leap = LeapMode::kPure;
    pure.set_effects(pure_fx);
    for (SoftwareRenderer* r : {&leap, &pure}) {
      r->set_volume(tube().volume);
      r->set_distance_field(tube().field);
    }
    for (size_t e = 0; e < edits.size(); ++e) {
      SCOPED_TRACE("edit " + std::to_string(e));
      ASSERT_GE(edits[e].transparent_up_to(), tube().field->lumen_max_hu);
      leap.set_transfer_function(edits[e]);
      pure.set_transfer_function(edits[e]);
      for (size_t k = 0; k < cams.size(); ++k) {
        std::vector<uint32_t> it_leap, it_pure;
        const Frame a = leap.render_with_iterations(cams[k], 36, 28, &it_leap);
        const Frame b = pure.render_with_iterations(cams[k], 36, 28, &it_pure);
        const bool new_prefix =
            e == 0 || edits[e].transparent_up_to() != edits[e - 1].transparent_up_to();
        EXPECT_EQ(a.stats.counters.at("cell_distance_built"), k == 0 && new_prefix ? 1.0 : 0.0);
        EXPECT_EQ(a.stats.leap_status, "valid");
        EXPECT_TRUE(a.image.rgba == b.image.rgba) << "pose " << k;
        EXPECT_EQ(a.stats.shaded, b.stats.shaded);
        EXPECT_EQ(b.stats.samples,
                  a.stats.samples + uint64_t(a.stats.counters.at("skipped_samples")));
        for (size_t i = 0; i < it_leap.size(); ++i) ASSERT_LE(it_leap[i], it_pure[i]) << i;
      }
    }
  }
  EXPECT_THROW(SoftwareRenderer({0, {{"cell_distance", "fast"}}}), InputError);
}

TEST(SoftwareRenderer, TogglingBackToAKnownTfReusesItsCellDistance) {
  const Camera cam = lumen_poses(22, 1)[0];
  SoftwareRenderer r({0, {{"cell_distance", "exact"}}});
  r.set_volume(tube().volume);
  r.set_distance_field(tube().field);
  const auto built = [&](const char* tf) {
    r.set_transfer_function(transfer_function_preset(tf));
    return r.render(cam, 24, 16).stats.counters.at("cell_distance_built");
  };
  EXPECT_EQ(built("wall"), 1.0);
  EXPECT_EQ(built("bone"), 1.0);    // another transparent prefix
  EXPECT_EQ(built("biopsy"), 0.0);  // transparent up to the same value as wall
  EXPECT_EQ(built("wall"), 0.0);
  EXPECT_EQ(built("bone"), 0.0);
  const Rendered fresh = render(cam, Effects{}, 24, 16, transfer_function_preset("bone"));
  r.set_transfer_function(transfer_function_preset("bone"));
  EXPECT_EQ(r.render(cam, 24, 16).image.rgba, fresh.frame.image.rgba);
}

TEST(SoftwareRenderer, CountsAreConsistent) {
  Effects fx;
  fx.early_termination = 0.9;
  const Rendered leap = render(lumen_poses(4, 1)[0], fx);
  const FrameStats& s = leap.frame.stats;
  EXPECT_EQ(s.rays, 40u * 32u);
  EXPECT_EQ(s.iterations, s.samples + s.leaps);
  EXPECT_LE(s.shaded, s.samples);
  EXPECT_LE(s.terminated_early, s.rays_hit);
  EXPECT_GT(s.rays_hit, 0u);
  EXPECT_GT(s.mean_empty_vox(), 0.0);
  uint64_t sum = 0;
  for (uint32_t it : leap.iterations) sum += it;
  EXPECT_EQ(sum, s.iterations);
  // The walk's vector trips (the roofline's demand): every lane trip is one lane of a vector
  // trip, and the subsets nest (a shading trip has a dense lane).
  ASSERT_EQ(s.counters.at("walk_packets"), 1.0);
  const double lanes = s.counters.at("walk.lanes"), trips = s.counters.at("walk.trips"),
               leap_trips = s.counters.at("walk.leap_trips");
  EXPECT_GE(lanes, 1.0);
  EXPECT_GT(trips, 0.0);
  EXPECT_GT(leap_trips, 0.0);
  EXPECT_LE(double(s.iterations), (trips + leap_trips) * lanes);
  EXPECT_GE(double(s.iterations) + 1.0, trips);  // each trip moves at least one lane
  EXPECT_LE(s.counters.at("walk.trips_shade"), s.counters.at("walk.trips_dense"));
  EXPECT_LE(s.counters.at("walk.trips_dense"), trips);
  EXPECT_LE(s.counters.at("walk.trips_open"), trips);
  EXPECT_GE(s.counters.at("walk.trips_shade"), 1.0);
  // Corner gathers, in vectors of eight corners: at most two a trip; with the cell register
  // (16 lanes, AVX-512) some samples stay in the cell their lane read last and gather nothing.
  const double corner_vectors = s.counters.at("walk.corner_vectors");
  EXPECT_GE(corner_vectors, 1.0);
  EXPECT_LE(corner_vectors, 2.0 * trips);
  if (lanes == 16.0) {
    EXPECT_LT(corner_vectors, 2.0 * trips);
  }
}

TEST(SoftwareRenderer, RejectsBadInput) {
  SoftwareRenderer r({});
  Camera cam;
  EXPECT_THROW(r.render(cam, 8, 8), std::logic_error);
  r.set_volume(tube().volume);
  EXPECT_THROW(r.render(cam, 0, 8), InputError);
  EXPECT_THROW(r.render(cam, 8, 8193), InputError);
  Camera nan_cam;
  nan_cam.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.render(nan_cam, 8, 8), InputError);
  Effects bad;
  bad.step_mm = 0.0;
  EXPECT_THROW(r.set_effects(bad), InputError);
  try {
    SoftwareRenderer unknown({0, {{"pipelines", "4"}}});
    FAIL() << "unknown parameter accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("partition"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SoftwareRenderer({0, {{"partition", "spiral"}}}), InputError);
  EXPECT_THROW(SoftwareRenderer({0, {{"tile", "16"}}}), InputError);
  EXPECT_THROW(SoftwareRenderer({-1, {}}), InputError);
  EXPECT_NO_THROW(r.render(cam, 8, 8));
}

TEST(SoftwareRenderer, FactoryCreatesIt) {
  auto r = make_renderer("software");
  EXPECT_EQ(r->name(), "software");
}

// The grid cache (set_grid_cache): a render that maps what an earlier one kept gives the same
// image as one that builds everything, and a rejected file is rebuilt with a note.
struct GridCacheRun {
  Frame frame;
  std::vector<std::string> notes;
};

GridCacheRun render_cached(const std::string& stem, std::shared_ptr<const DistanceField> field,
                           LeapMode mode = LeapMode::kLossless) {
  SoftwareRenderer r(RendererOptions{});
  GridCacheRun out;
  r.set_grid_cache(
      stem, [&out](const std::string& line) { out.notes.push_back(line); }, 0);
  r.set_volume(tube().volume);
  r.set_distance_field(std::move(field));
  r.set_transfer_function(transfer_function_preset("wall"));
  Effects fx;
  fx.leap = mode;
  r.set_effects(fx);
  Camera cam;
  const testing::Scene& s = tube();
  cam.position = glm::dvec3(s.axis_mm.x, s.axis_mm.y, 10.0);
  cam.look_at = cam.position + glm::dvec3(0.2, 0.1, 1.0);
  cam.up = glm::dvec3(0, 1, 0);
  out.frame = r.render(cam, 40, 32);
  return out;
}

struct CacheDir {
  std::filesystem::path path;
  CacheDir() {
    std::string t = (std::filesystem::temp_directory_path() / "leapcast-gc-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = t;
  }
  ~CacheDir() { std::filesystem::remove_all(path); }
  std::string stem() const { return (path / "tube").string(); }
};

TEST(SoftwareRendererGridCache, MappedGridsGiveTheBuiltImage) {
  const CacheDir dir;
  const GridCacheRun plain = render_cached("", tube().field);
  const GridCacheRun first = render_cached(dir.stem(), tube().field);
  EXPECT_TRUE(first.notes.empty());
  // Built onto their files and mapped from them, not held in memory.
  EXPECT_EQ(first.frame.stats.counters.at("grid_cache_volume"), 1.0);
  EXPECT_EQ(first.frame.stats.counters.at("grid_cache_ds"), 1.0);
  for (const char* f : {".records.grid", ".cellmax.grid", ".dsunits.grid", ".fieldcheck.grid"})
    EXPECT_TRUE(std::filesystem::exists(dir.stem() + f)) << f;
  const GridCacheRun second = render_cached(dir.stem(), tube().field);
  EXPECT_TRUE(second.notes.empty());
  EXPECT_EQ(second.frame.stats.counters.at("grid_cache_volume"), 1.0);
  EXPECT_EQ(second.frame.stats.counters.at("grid_cache_ds"), 1.0);
  EXPECT_EQ(second.frame.stats.leap_status, "valid");
  EXPECT_TRUE(plain.frame.image.rgba == first.frame.image.rgba);
  EXPECT_TRUE(plain.frame.image.rgba == second.frame.image.rgba);
  const GridCacheRun pure = render_cached(dir.stem(), tube().field, LeapMode::kPure);
  EXPECT_TRUE(pure.frame.image.rgba == second.frame.image.rgba);
}

TEST(SoftwareRendererGridCache, DeferredFieldIsLoadedOnlyWithoutKeptGrids) {
  const CacheDir dir;
  int loads = 0;
  const auto deferred = [&loads] {
    auto f = std::make_shared<DistanceField>(*tube().field);
    f->ds_mm.clear();
    const DistanceField& full = *tube().field;
    f->content_key = field_key(full);
    f->load = [&loads, &full] {
      ++loads;
      return full;
    };
    return f;
  };
  const GridCacheRun plain = render_cached("", tube().field);
  const GridCacheRun first = render_cached(dir.stem(), deferred());
  EXPECT_EQ(loads, 1);  // nothing kept yet: loaded, checked, and its grids kept
  const GridCacheRun second = render_cached(dir.stem(), deferred());
  EXPECT_EQ(loads, 1);  // rendered from the kept Ds units and verdict
  EXPECT_EQ(second.frame.stats.leap_status, "valid");
  EXPECT_TRUE(plain.frame.image.rgba == first.frame.image.rgba);
  EXPECT_TRUE(plain.frame.image.rgba == second.frame.image.rgba);
  std::filesystem::resize_file(dir.stem() + ".dsunits.grid", 5000);
  const GridCacheRun third = render_cached(dir.stem(), deferred());
  EXPECT_EQ(loads, 2);
  ASSERT_EQ(third.notes.size(), 1u);
  EXPECT_NE(third.notes[0].find("truncated"), std::string::npos) << third.notes[0];
  EXPECT_TRUE(plain.frame.image.rgba == third.frame.image.rgba);
}

// Grids written ahead by prep (write_grid_cache) are mapped by the first render, which then builds,
// loads and writes nothing and gives the image of a render without a cache.
TEST(SoftwareRendererGridCache, GridsWrittenByPrepAreMappedByTheFirstRender) {
  const CacheDir dir;
  const GridCacheRun plain = render_cached("", tube().field);
  const GridCacheWritten w = write_grid_cache(dir.stem(), *tube().volume, *tube().field,
                                              transfer_function_preset("wall"), Effects{}.step_mm);
  EXPECT_EQ(w.note, "");
  EXPECT_EQ(w.files.size(), 5u);
  std::map<std::string, std::filesystem::file_time_type> before;
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    before[e.path().string()] = e.last_write_time();
  int loads = 0;
  auto f = std::make_shared<DistanceField>(*tube().field);
  f->ds_mm.clear();
  f->content_key = field_key(*tube().field);
  f->load = [&loads] {
    ++loads;
    return *tube().field;
  };
  const GridCacheRun first = render_cached(dir.stem(), f);
  EXPECT_TRUE(first.notes.empty());
  EXPECT_EQ(loads, 0);
  EXPECT_EQ(first.frame.stats.counters.at("grid_cache_volume"), 1.0);
  EXPECT_EQ(first.frame.stats.counters.at("grid_cache_ds"), 1.0);
  EXPECT_EQ(first.frame.stats.leap_status, "valid");
  EXPECT_TRUE(plain.frame.image.rgba == first.frame.image.rgba);
  std::map<std::string, std::filesystem::file_time_type> after;
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    after[e.path().string()] = e.last_write_time();
  EXPECT_EQ(before, after);  // nothing written or replaced
}

std::map<std::string, std::string> file_bytes(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    out[e.path().filename().string()] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return out;
}

// A render that finds no grid files streams them with prep's writer: the five files it leaves
// are byte for byte those write_grid_cache() writes, whether the field comes loaded or deferred.
TEST(SoftwareRendererGridCache, GridsARenderBuildsAreWhatPrepWrites) {
  const CacheDir by_prep;
  write_grid_cache(by_prep.stem(), *tube().volume, *tube().field, transfer_function_preset("wall"),
                   Effects{}.step_mm);
  const auto want = file_bytes(by_prep.path);
  ASSERT_EQ(want.size(), 5u);
  const CacheDir by_render;
  const GridCacheRun plain = render_cached("", tube().field);
  const GridCacheRun built = render_cached(by_render.stem(), tube().field);
  EXPECT_TRUE(built.notes.empty());
  EXPECT_TRUE(built.frame.image.rgba == plain.frame.image.rgba);
  EXPECT_TRUE(file_bytes(by_render.path) == want);
  const CacheDir deferred_dir;
  auto f = std::make_shared<DistanceField>(*tube().field);
  f->ds_mm.clear();
  f->content_key = field_key(*tube().field);
  f->load = [] { return *tube().field; };
  const GridCacheRun deferred = render_cached(deferred_dir.stem(), f);
  EXPECT_TRUE(deferred.frame.image.rgba == plain.frame.image.rgba);
  EXPECT_TRUE(file_bytes(deferred_dir.path) == want);
}

TEST(SoftwareRendererGridCache, CorruptOrStaleFilesAreRebuiltWithANote) {
  const CacheDir dir;
  const GridCacheRun plain = render_cached("", tube().field);
  render_cached(dir.stem(), tube().field);
  const std::string records = dir.stem() + ".records.grid";
  {
    std::fstream f(records, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(std::filesystem::file_size(records) / 2));
    f.put('\x7f');
  }
  const GridCacheRun corrupt = render_cached(dir.stem(), tube().field);
  ASSERT_EQ(corrupt.notes.size(), 1u);
  EXPECT_NE(corrupt.notes[0].find("corrupt"), std::string::npos) << corrupt.notes[0];
  EXPECT_EQ(corrupt.frame.stats.counters.at("grid_cache_volume"), 1.0);  // rewritten, mapped
  EXPECT_TRUE(plain.frame.image.rgba == corrupt.frame.image.rgba);
  const GridCacheRun rebuilt = render_cached(dir.stem(), tube().field);
  EXPECT_TRUE(rebuilt.notes.empty());
  EXPECT_EQ(rebuilt.frame.stats.counters.at("grid_cache_volume"), 1.0);

  // Another volume under the same name: every kept grid is stale.
  SoftwareRenderer r(RendererOptions{});
  std::vector<std::string> notes;
  r.set_grid_cache(
      dir.stem(), [&notes](const std::string& line) { notes.push_back(line); }, 0);
  auto other = std::make_shared<Volume>(*tube().volume);
  other->hu[other->hu.size() / 2] += 1;
  r.set_volume(other);
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("stale"), std::string::npos) << notes[0];
}

}  // namespace
}  // namespace leapcast::software
