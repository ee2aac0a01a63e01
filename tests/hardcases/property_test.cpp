// Random scenes: small cavity volumes, random cameras, TFs, steps and effects. On software and
// exact, lossless leap must equal pure, nothing may be non-finite and every ray must end within
// the iteration bound. The seed is printed; set LEAPCAST_SEED to replay one.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include <glm/geometric.hpp>

#include "hard_scenes.hpp"

namespace leapcast::hardcases {
namespace {

constexpr int kScenes = 40;

uint64_t base_seed() {
  if (const char* s = std::getenv("LEAPCAST_SEED")) return std::strtoull(s, nullptr, 10);
  return 20240501;
}

// Tissue with air bubbles carved out (a cavity network) or air with tissue blobs, plus noise.
World random_world(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> dim(6, 22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const glm::ivec3 dims{dim(rng), dim(rng), dim(rng)};
  const glm::dvec3 sp{0.4 + 0.8 * u(rng), 0.4 + 0.8 * u(rng), 0.4 + 0.8 * u(rng)};
  const bool cavities = u(rng) < 0.6;
  struct Ball {
    glm::dvec3 c;
    double r;
  };
  std::vector<Ball> balls(1 + rng() % 5);
  for (Ball& b : balls) {
    b.c = glm::dvec3(u(rng), u(rng), u(rng)) * glm::dvec3(dims);
    b.r = 1.0 + u(rng) * 0.4 * double(std::max({dims.x, dims.y, dims.z}));
  }
  std::normal_distribution<double> noise(0.0, 20.0 * u(rng));
  const int16_t tissue = int16_t(-300 + int(u(rng) * 1500));
  return make_world(dims, sp, [&](int x, int y, int z) {
    bool in = false;
    for (const Ball& b : balls) in = in || glm::length(glm::dvec3(x, y, z) - b.c) < b.r;
    const double base = (cavities ? !in : in) ? tissue : kAir;
    return int16_t(std::clamp(base + noise(rng), -1024.0, 3071.0));
  });
}

TransferFunction random_tf(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int pick = int(rng() % 5);
  if (pick < 3) return transfer_function_preset(transfer_function_preset_names()[pick]);
  // A random ramp; sometimes starting below the lumen threshold so leaping must fall back.
  const double start = -900.0 + 800.0 * u(rng);
  return TransferFunction({{start, u(rng), u(rng), u(rng), 0.0},
                           {start + 1 + 400 * u(rng), u(rng), u(rng), u(rng), u(rng)},
                           {3071, u(rng), u(rng), u(rng), u(rng)}},
                          "random");
}

TEST(Property, RandomScenesLeapEqualsPureAndStayBounded) {
  const uint64_t seed = base_seed();
  std::printf("property_test: LEAPCAST_SEED=%llu\n", static_cast<unsigned long long>(seed));
  for (int n = 0; n < kScenes; ++n) {
    std::mt19937_64 rng(seed + uint64_t(n));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Case c;
    c.name = "scene " + std::to_string(n);
    c.world = random_world(rng);
    c.custom_tf = random_tf(rng);
    const glm::dvec3 ext = glm::dvec3(c.world.volume->dims) * c.world.volume->spacing_mm;
    const glm::dvec3 from = (glm::dvec3(u(rng), u(rng), u(rng)) * 1.4 - 0.2) * ext;
    glm::dvec3 to = glm::dvec3(u(rng), u(rng), u(rng)) * ext;
    if (glm::length(to - from) < 1e-3) to += glm::dvec3(1, 0, 0);
    c.camera.position = from;
    c.camera.look_at = to;
    c.camera.up =
        std::fabs(glm::normalize(to - from).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    c.camera.fov_y_deg = 20 + 120 * u(rng);
    c.effects.step_mm = std::exp(std::log(0.05) + u(rng) * std::log(2.0 / 0.05));
    c.effects.shading = Shading(rng() % 3);
    c.effects.gradient = rng() % 2 ? Gradient::kCell : Gradient::kCentral;
    const double erts[3] = {1.0, 0.95, 0.5};
    c.effects.early_termination = erts[rng() % 3];
    c.width = 8 + int(rng() % 12);
    c.height = 8 + int(rng() % 12);
    check_case(c, "LEAPCAST_SEED=" + std::to_string(seed + uint64_t(n)) + " (replay scene 0) ",
               {"software", "exact"});
    if (HasFailure()) break;
  }
}

}  // namespace
}  // namespace leapcast::hardcases
