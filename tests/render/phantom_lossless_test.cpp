// Lossless leap == pure on the preprocessing pipeline's phantoms, from random poses in the lumen.
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "leapcast/prep/cleanse.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "software_renderer.hpp"

namespace leapcast {
namespace {

struct PhantomScene {
  std::shared_ptr<Volume> volume;
  std::shared_ptr<DistanceField> field;
  Camera suggested;
};

// "colon_cleansed": the colon with its pool cleansed, so poses reach into the former pool.
PhantomScene make_scene(const std::string& name) {
  const bool cleansed = name == "colon_cleansed";
  const std::string kind = cleansed ? "colon" : name;
  prep::PhantomOptions o;
  o.kind = kind;
  o.seed = 3;
  o.dims = kind == "pipe" ? glm::ivec3{96, 96, 64} : glm::ivec3{128, 128, 112};
  prep::Phantom p = prep::make_phantom(o);
  PhantomScene s;
  s.volume =
      std::make_shared<Volume>(cleansed ? prep::cleanse_volume(p.volume) : std::move(p.volume));
  prep::PrepResult r = prep::prepare(*s.volume);
  s.field = std::make_shared<DistanceField>(std::move(r.field));
  s.suggested = r.camera;
  return s;
}

// Poses in the lumen: the suggested camera, then random lumen voxels at least 1 mm from the wall
// looking in random directions, and some within a voxel of the wall looking along it (grazing).
std::vector<Camera> lumen_poses(const PhantomScene& s, uint32_t seed, int count) {
  const DistanceField& f = *s.field;
  std::vector<size_t> open, near_wall;
  for (size_t i = 0; i < f.ds_mm.size(); ++i) {
    if (f.ds_mm[i] >= 1.0f) open.push_back(i);
    if (f.ds_mm[i] > 0.0f && f.ds_mm[i] < 0.8f) near_wall.push_back(i);
  }
  EXPECT_FALSE(open.empty());
  EXPECT_FALSE(near_wall.empty());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto world = [&](size_t i) {
    const int x = int(i % size_t(f.dims.x));
    const int y = int(i / size_t(f.dims.x) % size_t(f.dims.y));
    const int z = int(i / (size_t(f.dims.x) * size_t(f.dims.y)));
    return s.volume->world_of_index(glm::dvec3(x, y, z) + glm::dvec3(u(rng), u(rng), u(rng)) - 0.5);
  };
  std::vector<Camera> cams{s.suggested};
  for (int k = 0; k < count; ++k) {
    const bool graze = k % 4 == 3;
    const std::vector<size_t>& pool = graze ? near_wall : open;
    Camera c;
    c.position = world(pool[size_t(u(rng) * double(pool.size())) % pool.size()]);
    const double theta = std::acos(2 * u(rng) - 1), phi = 6.283185 * u(rng);
    glm::dvec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    if (graze) d = glm::normalize(glm::dvec3(0.05 * d.x, 0.05 * d.y, 1.0));
    c.look_at = c.position + d;
    c.up = std::fabs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    c.fov_y_deg = 50 + 40 * u(rng);
    cams.push_back(c);
  }
  return cams;
}

class PhantomLossless : public ::testing::TestWithParam<std::string> {};

TEST_P(PhantomLossless, LeapEqualsPureFromRandomLumenPoses) {
  const PhantomScene s = make_scene(GetParam());
  const uint32_t seed = 4242;
  const auto cams = lumen_poses(s, seed, 24);
  ASSERT_GE(cams.size(), 21u);
  uint64_t pure_iterations = 0, leap_iterations = 0;
  for (size_t k = 0; k < cams.size(); ++k) {
    SCOPED_TRACE(GetParam() + " seed " + std::to_string(seed) + " pose " + std::to_string(k));
    Frame frames[2];
    std::vector<uint32_t> iterations[2];
    for (int m = 0; m < 2; ++m) {
      software::SoftwareRenderer r({2, {}});
      r.set_volume(s.volume);
      r.set_distance_field(s.field);
      Effects fx;
      fx.leap = m == 0 ? LeapMode::kPure : LeapMode::kLossless;
      r.set_effects(fx);
      frames[m] = r.render_with_iterations(cams[k], 48, 40, &iterations[m]);
    }
    const FrameStats &pure = frames[0].stats, &leap = frames[1].stats;
    EXPECT_EQ(leap.leap_status, "valid");
    EXPECT_TRUE(frames[0].image.rgba == frames[1].image.rgba) << "images differ";
    EXPECT_EQ(pure.shaded, leap.shaded);
    EXPECT_EQ(pure.samples, leap.samples + uint64_t(leap.counters.at("skipped_samples")));
    EXPECT_EQ(pure.rays_hit, leap.rays_hit);
    EXPECT_EQ(pure.counters.at("nonfinite_pixels"), 0.0);
    size_t worse = 0;
    for (size_t i = 0; i < iterations[0].size(); ++i) worse += iterations[1][i] > iterations[0][i];
    EXPECT_EQ(worse, 0u) << "rays where leap took more iterations than pure";
    pure_iterations += pure.iterations;
    leap_iterations += leap.iterations;
  }
  EXPECT_LT(leap_iterations, pure_iterations);
}

INSTANTIATE_TEST_SUITE_P(Phantoms, PhantomLossless,
                         ::testing::Values("pipe", "colon", "colon_cleansed"));

}  // namespace
}  // namespace leapcast
