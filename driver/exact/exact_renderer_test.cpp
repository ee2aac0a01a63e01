// The exact backend: lossless leaping bit for bit, agreement with the float backend, options,
// determinism and input errors.
#include "exact_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <glm/geometric.hpp>

#include "test_scene.hpp"

namespace leapcast::exact {
namespace {

const PipeScene& scene() {
  // Anisotropic voxels, like CT: 0.7 x 0.7 x 1 mm, a pipe of 17 mm radius.
  static const PipeScene s = make_pipe_scene(64, 56, 0.7, 1.0, 17.0);
  return s;
}

ExactRenderer make(const Effects& fx, int threads = 0) {
  RendererOptions opt;
  opt.threads = threads;
  ExactRenderer r(opt);
  r.set_volume(scene().volume);
  r.set_distance_field(scene().field);
  r.set_transfer_function(transfer_function_preset("wall"));
  r.set_effects(fx);
  return r;
}

struct Pose {
  Camera camera;
  std::string what;
};

std::vector<Pose> poses(uint64_t seed) {
  const PipeScene& s = scene();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const glm::dvec3 axis = glm::normalize(s.axis_end - s.axis_start);
  const double len = glm::length(s.axis_end - s.axis_start);
  std::vector<Pose> out;
  for (int n = 0; n < 22; ++n) {
    Pose p;
    const double r = 0.7 * s.radius_mm * std::sqrt(0.5 * (u(rng) + 1));
    const double phi = 3.14159265 * u(rng);
    p.camera.position = s.axis_start + axis * (len * (0.15 + 0.35 * (u(rng) + 1))) +
                        glm::dvec3(r * std::cos(phi), r * std::sin(phi), 0);
    p.camera.look_at = p.camera.position + glm::dvec3(u(rng), u(rng), u(rng) + 1.2);
    p.camera.up = {u(rng), 1, u(rng)};
    p.camera.fov_y_deg = 40 + 50 * (u(rng) + 1);
    p.what = "random " + std::to_string(n);
    out.push_back(p);
  }
  const glm::dvec3 mid = s.axis_start + axis * (0.3 * len);
  // Axis-aligned view down the pipe from a voxel corner (zero direction components).
  Pose aligned;
  aligned.camera.position =
      glm::round(mid / scene().volume->spacing_mm) * scene().volume->spacing_mm;
  aligned.camera.look_at = aligned.camera.position + axis;
  aligned.camera.up = {0, 1, 0};
  aligned.camera.fov_y_deg = 60;
  aligned.what = "axis-aligned from a voxel centre";
  out.push_back(aligned);
  // Grazing: close to the wall, looking parallel to it (a narrow field of view so most rays
  // run just above the wall for a long way).
  Pose graze;
  graze.camera.position = mid + glm::dvec3(0.85 * s.radius_mm, 0, 0);
  graze.camera.look_at = graze.camera.position + axis + glm::dvec3(0.02, 0, 0);
  graze.camera.up = {1, 0, 0};
  graze.camera.fov_y_deg = 10;
  graze.what = "grazing along the wall";
  out.push_back(graze);
  // Parallel to the wall at about one step above it.
  Pose parallel;
  parallel.camera.position = mid + glm::dvec3(0, s.radius_mm - 1.6, 0);
  parallel.camera.look_at = parallel.camera.position + axis;
  parallel.camera.up = {0, 1, 0};
  parallel.camera.fov_y_deg = 5;
  parallel.what = "parallel, just above the wall";
  out.push_back(parallel);
  // Orthographic: down the pipe from inside, exactly along the axis from a voxel centre (zero
  // direction components on every ray, origins on the lattice), and a tilted one from outside.
  Pose ortho;
  ortho.camera = aligned.camera;
  ortho.camera.projection = Projection::kOrthographic;
  ortho.camera.ortho_height_mm = 1.6 * s.radius_mm;
  ortho.what = "orthographic, axis-aligned from a voxel centre";
  out.push_back(ortho);
  Pose tilted;
  tilted.camera.position = s.axis_start - axis * 5.0 + glm::dvec3(1.5, -2.0, 0.0);
  tilted.camera.look_at = tilted.camera.position + axis + glm::dvec3(0.05, 0.03, 0.0);
  tilted.camera.up = {0.2, 1, 0};
  tilted.camera.projection = Projection::kOrthographic;
  tilted.camera.ortho_height_mm = 2.4 * s.radius_mm;
  tilted.what = "orthographic, tilted, from outside the volume";
  out.push_back(tilted);
  return out;
}

Camera ortho_camera() {
  const PipeScene& s = scene();
  Camera cam;
  cam.position = s.axis_start + glm::dvec3(3.0, -2.0, -4.0);
  cam.look_at = s.axis_end + glm::dvec3(-4.0, 3.0, 0.0);
  cam.up = {0, 1, 0};
  cam.projection = Projection::kOrthographic;
  cam.ortho_height_mm = 2.0 * s.radius_mm;
  return cam;
}

TEST(Exact, LosslessLeapIsBitIdenticalToPure) {
  const uint64_t seed = std::random_device{}();
  std::printf("Exact.Lossless seed %llu\n", static_cast<unsigned long long>(seed));
  const Shading shadings[3] = {Shading::kPhong, Shading::kNone, Shading::kDiffuse};
  uint64_t leaps = 0, pure_iters = 0, leap_iters = 0;
  int n = 0;
  for (const Pose& pose : poses(seed)) {
    Effects fx;
    fx.shading = shadings[n % 3];
    fx.gradient = n % 2 ? Gradient::kCell : Gradient::kCentral;
    fx.early_termination = n % 4 == 3 ? 1.0 : 0.95;
    fx.step_mm = n % 5 == 4 ? 0.7 : 0.25;
    ++n;
    fx.leap = LeapMode::kPure;
    ExactRenderer pure = make(fx);
    fx.leap = LeapMode::kLossless;
    ExactRenderer leap = make(fx);
    std::vector<dp::RayResult> a, b;
    const Frame fa = pure.render_rays(pose.camera, 40, 32, &a);
    const Frame fb = leap.render_rays(pose.camera, 40, 32, &b);
    ASSERT_EQ(fb.stats.leap_status, "valid");
    ASSERT_EQ(fb.stats.method, "leap");
    ASSERT_EQ(fa.image.rgba, fb.image.rgba) << pose.what;
    EXPECT_EQ(fa.stats.shaded, fb.stats.shaded) << pose.what;
    EXPECT_EQ(fa.stats.rays_hit, fb.stats.rays_hit) << pose.what;
    EXPECT_EQ(fa.stats.terminated_early, fb.stats.terminated_early) << pose.what;
    EXPECT_EQ(fa.stats.empty_vox_sum, fb.stats.empty_vox_sum) << pose.what;
    EXPECT_LE(fb.stats.samples, fa.stats.samples) << pose.what;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_LE(b[i].iterations, a[i].iterations) << pose.what << " ray " << i;
      ASSERT_EQ(a[i].first_hit_t, b[i].first_hit_t) << pose.what << " ray " << i;
      ASSERT_EQ(a[i].shaded, b[i].shaded) << pose.what << " ray " << i;
    }
    leaps += fb.stats.leaps;
    pure_iters += fa.stats.iterations;
    leap_iters += fb.stats.iterations;
  }
  std::printf("iterations pure %llu, leap %llu (%llu leaps)\n",
              static_cast<unsigned long long>(pure_iters),
              static_cast<unsigned long long>(leap_iters), static_cast<unsigned long long>(leaps));
  EXPECT_LT(leap_iters * 2, pure_iters);
}

TEST(Exact, AgreesWithTheFloatBackend) {
  const PipeScene& s = scene();
  Camera cam;
  cam.position = s.axis_start + glm::dvec3(3.0, -2.0, 8.0);
  cam.look_at = s.axis_end + glm::dvec3(-4.0, 3.0, 0.0);
  cam.up = {0, 1, 0};
  cam.fov_y_deg = 80;
  struct Case {
    const char* tf;
    Shading shading;
    Gradient gradient;
    double step;
  };
  const Case cases[] = {{"wall", Shading::kNone, Gradient::kCentral, 0.25},
                        {"wall", Shading::kPhong, Gradient::kCentral, 0.25},
                        {"wall", Shading::kPhong, Gradient::kCell, 0.5},
                        {"biopsy", Shading::kDiffuse, Gradient::kCentral, 0.25},
                        {"biopsy", Shading::kPhong, Gradient::kCentral, 1.0}};
  for (const Case& c : cases) {
    Effects fx;
    fx.shading = c.shading;
    fx.gradient = c.gradient;
    fx.step_mm = c.step;
    auto soft = make_renderer("software");
    soft->set_volume(s.volume);
    soft->set_distance_field(s.field);
    soft->set_transfer_function(transfer_function_preset(c.tf));
    soft->set_effects(fx);
    ExactRenderer ex = make(fx);
    ex.set_transfer_function(transfer_function_preset(c.tf));
    const Frame a = soft->render(cam, 96, 96);
    const Frame b = ex.render(cam, 96, 96);
    const double psnr = psnr_rgb(a.image, b.image);
    std::printf("software vs exact, %s, %s, %s, step %.2f: PSNR %.2f dB\n", c.tf,
                to_string(c.shading).c_str(), to_string(c.gradient).c_str(), c.step, psnr);
    // The bound documented in docs/architecture.md ("Accuracy").
    EXPECT_GE(psnr, 45.0);
    EXPECT_NEAR(double(a.stats.rays_hit), double(b.stats.rays_hit), 0.01 * 96 * 96);
    // Leap sample counts are each backend's own (software leaps on a cell-level chessboard
    // distance since e60ac48, exact on Ds with a 1.5|h| margin); pure frames visit the same
    // positions up to float-versus-fixed-point ray clipping.
    Effects pure = fx;
    pure.leap = LeapMode::kPure;
    soft->set_effects(pure);
    ex.set_effects(pure);
    const Frame pa = soft->render(cam, 96, 96);
    const Frame pb = ex.render(cam, 96, 96);
    EXPECT_NEAR(double(pa.stats.samples), double(pb.stats.samples),
                0.01 * double(pa.stats.samples));
  }
}

TEST(Exact, OrthographicAgreesWithTheFloatBackend) {
  const PipeScene& s = scene();
  const Camera cam = ortho_camera();
  for (Shading sh : {Shading::kNone, Shading::kPhong}) {
    Effects fx;
    fx.shading = sh;
    auto soft = make_renderer("software");
    soft->set_volume(s.volume);
    soft->set_distance_field(s.field);
    soft->set_transfer_function(transfer_function_preset("wall"));
    soft->set_effects(fx);
    ExactRenderer ex = make(fx);
    const Frame a = soft->render(cam, 96, 80);
    const Frame b = ex.render(cam, 96, 80);
    const double psnr = psnr_rgb(a.image, b.image);
    std::printf("orthographic software vs exact, %s: PSNR %.2f dB, %llu of %d rays hit\n",
                to_string(sh).c_str(), psnr, static_cast<unsigned long long>(b.stats.rays_hit),
                96 * 80);
    EXPECT_GE(psnr, 45.0);
    EXPECT_GT(b.stats.rays_hit, 0u);
    EXPECT_NEAR(double(a.stats.rays_hit), double(b.stats.rays_hit), 0.01 * 96 * 80);
  }
}

TEST(Exact, ThreadCountDoesNotChangeAnything) {
  Effects fx;
  ExactRenderer one = make(fx, 1);
  ExactRenderer two = make(fx, 2);
  const Camera cam = poses(7).front().camera;
  const Frame a = one.render(cam, 50, 30);
  const Frame b = two.render(cam, 50, 30);
  EXPECT_EQ(a.image.rgba, b.image.rgba);
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
  EXPECT_EQ(a.stats.samples, b.stats.samples);
  EXPECT_EQ(a.stats.leaps, b.stats.leaps);
  EXPECT_EQ(a.stats.empty_vox_sum, b.stats.empty_vox_sum);
}

TEST(Exact, InvalidFieldFallsBackToPure) {
  Effects fx;
  ExactRenderer r = make(fx);
  r.set_transfer_function(transfer_function_preset("air-opaque"));
  const Frame f = r.render(poses(3).front().camera, 24, 24);
  EXPECT_EQ(f.stats.leap_status, "fallback-pure");
  EXPECT_EQ(f.stats.method, "pure");
  EXPECT_EQ(f.stats.leaps, 0u);
  EXPECT_EQ(f.stats.iterations, f.stats.samples);
}

TEST(Exact, PaperModeLeapsFartherThanLossless) {
  Effects fx;
  fx.leap = LeapMode::kLossless;
  ExactRenderer lossless = make(fx);
  fx.leap = LeapMode::kPaper;
  ExactRenderer paper = make(fx);
  const Camera cam = poses(11).front().camera;
  const Frame a = lossless.render(cam, 32, 32);
  const Frame b = paper.render(cam, 32, 32);
  EXPECT_EQ(b.stats.method, "paper");
  EXPECT_LT(b.stats.iterations, a.stats.iterations);
  EXPECT_GT(psnr_rgb(a.image, b.image), 20.0);
}

// The linear memory view (the default) against the 8 banks read as the hardware does: every
// ray's pixel, counts and first hit, over every effect combination, both steps and every pose
// (the grazing and axis-aligned ones put cells and neighbours on the volume border).
TEST(Exact, LinearMemoryViewIsBitIdenticalToTheBanks) {
  int frames = 0;
  for (LeapMode leap : {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper}) {
    for (Shading sh : {Shading::kNone, Shading::kDiffuse, Shading::kPhong}) {
      for (Gradient g : {Gradient::kCentral, Gradient::kCell}) {
        if (sh == Shading::kNone && g == Gradient::kCell) continue;
        for (bool ert : {false, true}) {
          Effects fx;
          fx.leap = leap;
          fx.shading = sh;
          fx.gradient = g;
          fx.early_termination = ert ? 0.95 : 1.0;
          fx.step_mm = ert ? 0.25 : 0.6;
          RendererOptions lin_opt, bank_opt;
          lin_opt.params["memory"] = "linear";
          bank_opt.params["memory"] = "banked";
          ExactRenderer lin(lin_opt), bank(bank_opt);
          for (ExactRenderer* r : {&lin, &bank}) {
            r->set_volume(scene().volume);
            r->set_distance_field(scene().field);
            r->set_transfer_function(transfer_function_preset(ert ? "wall" : "biopsy"));
            r->set_effects(fx);
          }
          for (const Pose& p : poses(5)) {
            std::vector<dp::RayResult> a, b;
            const Frame fa = lin.render_rays(p.camera, 20, 16, &a);
            const Frame fb = bank.render_rays(p.camera, 20, 16, &b);
            ASSERT_EQ(fa.image.rgba, fb.image.rgba) << p.what;
            ASSERT_EQ(a, b) << p.what;
            ++frames;
          }
        }
      }
    }
  }
  EXPECT_EQ(frames, 3 * 5 * 2 * 27);
}

TEST(Exact, OptionsAndInputErrors) {
  RendererOptions opt;
  opt.params["pos_frac_bits"] = "12";
  opt.params["weight_bits"] = "6";
  EXPECT_EQ(ExactRenderer(opt).config().weight_bits, 6);
  opt.params["acc_frac_bits"] = "99";
  EXPECT_THROW(ExactRenderer{opt}, InputError);
  RendererOptions unknown;
  unknown.params["pipelines"] = "4";
  EXPECT_THROW(ExactRenderer{unknown}, InputError);
  RendererOptions junk;
  junk.params["weight_bits"] = "8x";
  EXPECT_THROW(ExactRenderer{junk}, InputError);
  RendererOptions memory;
  memory.params["memory"] = "flat";
  EXPECT_THROW(ExactRenderer{memory}, InputError);

  ExactRenderer r{RendererOptions{}};
  EXPECT_THROW(r.render(Camera{}, 8, 8), std::logic_error);
  auto big = std::make_shared<Volume>();
  big->dims = {2000, 1, 1};
  big->hu.assign(big->voxel_count(), 0);
  EXPECT_THROW(r.set_volume(big), InputError);
  ExactRenderer ok = make(Effects{});
  Camera far;
  far.position = {1e6, 0, 0};
  far.look_at = {0, 0, 0};
  EXPECT_THROW(ok.render(far, 8, 8), InputError);
  EXPECT_THROW(ok.render(poses(1).front().camera, 0, 8), InputError);
  // The fixed-point datapath has no Sobel gradient (docs/image-quality.md).
  Effects sobel;
  sobel.gradient = Gradient::kSobel;
  try {
    ok.set_effects(sobel);
    ADD_FAILURE() << "sobel accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("software-only"), std::string::npos) << e.what();
  }
}

TEST(Exact, IsInTheRegistry) {
  auto r = make_renderer("exact");
  EXPECT_EQ(r->name(), "exact");
}

}  // namespace
}  // namespace leapcast::exact
