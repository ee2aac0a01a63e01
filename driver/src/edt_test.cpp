#include "leapcast/edt.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace leapcast {
namespace {

size_t index_of(glm::ivec3 d, int x, int y, int z) {
  return (static_cast<size_t>(z) * d.y + y) * d.x + x;
}

// The definition, evaluated directly: nearest outside voxel centre, in mm.
std::vector<float> brute_force(const std::vector<uint8_t>& inside, glm::ivec3 d, glm::dvec3 s) {
  std::vector<float> out(inside.size(), 0.0f);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        if (!inside[index_of(d, x, y, z)]) continue;
        double best = std::numeric_limits<double>::infinity();
        for (int c = 0; c < d.z; ++c)
          for (int b = 0; b < d.y; ++b)
            for (int a = 0; a < d.x; ++a) {
              if (inside[index_of(d, a, b, c)]) continue;
              const double dx = (a - x) * s.x, dy = (b - y) * s.y, dz = (c - z) * s.z;
              best = std::min(best, dx * dx + dy * dy + dz * dz);
            }
        out[index_of(d, x, y, z)] = std::isinf(best) ? std::numeric_limits<float>::max()
                                                     : static_cast<float>(std::sqrt(best));
      }
  return out;
}

void expect_matches_brute_force(const std::vector<uint8_t>& inside, glm::ivec3 d, glm::dvec3 s) {
  const std::vector<float> fast = euclidean_distance_mm(inside, d, s);
  const std::vector<float> slow = brute_force(inside, d, s);
  ASSERT_EQ(fast.size(), slow.size());
  for (size_t i = 0; i < fast.size(); ++i) {
    ASSERT_NEAR(fast[i], slow[i], 1e-5 * std::max(1.0f, slow[i])) << "voxel " << i;
  }
}

TEST(Edt, MatchesBruteForceOnRandomAnisotropicVolumes) {
  for (unsigned seed : {1u, 2u, 3u, 17u, 4242u, 90210u}) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> dim(1, 20);
    std::uniform_real_distribution<double> spacing(0.3, 2.5);
    std::uniform_real_distribution<double> density(0.02, 0.6);
    const glm::ivec3 d{dim(rng), dim(rng), dim(rng)};
    const glm::dvec3 s{spacing(rng), spacing(rng), spacing(rng)};
    std::bernoulli_distribution outside(density(rng));
    std::vector<uint8_t> inside(static_cast<size_t>(d.x) * d.y * d.z);
    for (auto& v : inside) v = outside(rng) ? 0 : 1;
    std::printf("seed %u: %dx%dx%d spacing %.3f %.3f %.3f\n", seed, d.x, d.y, d.z, s.x, s.y, s.z);
    SCOPED_TRACE(seed);
    expect_matches_brute_force(inside, d, s);
  }
}

TEST(Edt, AllInsideIsLargestFloat) {
  const glm::ivec3 d{5, 4, 3};
  std::vector<uint8_t> inside(60, 1);
  for (float v : euclidean_distance_mm(inside, d, {0.7, 0.7, 1.0})) {
    EXPECT_EQ(v, std::numeric_limits<float>::max());
  }
}

TEST(Edt, AllOutsideIsZero) {
  std::vector<uint8_t> inside(24, 0);
  for (float v : euclidean_distance_mm(inside, {2, 3, 4}, {1.0, 2.0, 3.0})) EXPECT_EQ(v, 0.0f);
}

TEST(Edt, SingleOutsideVoxelGivesDistanceToIt) {
  const glm::ivec3 d{11, 7, 9};
  const glm::dvec3 s{0.5, 0.9, 2.0};
  std::vector<uint8_t> inside(static_cast<size_t>(d.x) * d.y * d.z, 1);
  inside[index_of(d, 3, 5, 2)] = 0;
  const std::vector<float> ds = euclidean_distance_mm(inside, d, s);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        const double expect = std::sqrt(std::pow((x - 3) * s.x, 2) + std::pow((y - 5) * s.y, 2) +
                                        std::pow((z - 2) * s.z, 2));
        ASSERT_NEAR(ds[index_of(d, x, y, z)], expect, 1e-5 * std::max(1.0, expect));
      }
  expect_matches_brute_force(inside, d, s);
}

TEST(Edt, OneVoxelThickWallsOfAHollowBox) {
  const glm::ivec3 d{12, 10, 8};
  const glm::dvec3 s{0.7, 0.7, 1.3};
  std::vector<uint8_t> inside(static_cast<size_t>(d.x) * d.y * d.z, 1);
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) {
        // Shell one voxel thick at x=2, x=9, y=1, y=8, z=1, z=6; inside and outside of it are
        // lumen.
        const bool in_box = x >= 2 && x <= 9 && y >= 1 && y <= 8 && z >= 1 && z <= 6;
        const bool on_face = x == 2 || x == 9 || y == 1 || y == 8 || z == 1 || z == 6;
        if (in_box && on_face) inside[index_of(d, x, y, z)] = 0;
      }
  expect_matches_brute_force(inside, d, s);
  // The voxel next to a wall is exactly one spacing away from it.
  const std::vector<float> ds = euclidean_distance_mm(inside, d, s);
  EXPECT_NEAR(ds[index_of(d, 3, 4, 3)], 0.7f, 1e-6);
  EXPECT_NEAR(ds[index_of(d, 5, 4, 2)], 1.3f, 1e-6);
}

TEST(Edt, OneVoxelThickPlaneAndSingleLines) {
  for (glm::ivec3 d :
       {glm::ivec3{1, 1, 17}, glm::ivec3{17, 1, 1}, glm::ivec3{1, 9, 1}, glm::ivec3{6, 6, 1}}) {
    const glm::dvec3 s{0.5, 1.5, 0.8};
    std::vector<uint8_t> inside(static_cast<size_t>(d.x) * d.y * d.z, 1);
    inside[inside.size() / 2] = 0;
    expect_matches_brute_force(inside, d, s);
  }
}

TEST(Edt, ProgressEndsAtOneAndIsMonotonic) {
  const glm::ivec3 d{64, 48, 40};
  std::vector<uint8_t> inside(static_cast<size_t>(d.x) * d.y * d.z, 1);
  inside[0] = 0;
  std::vector<double> seen;
  euclidean_distance_mm(inside, d, {1.0, 1.0, 1.0}, [&](double f) { seen.push_back(f); });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  EXPECT_LE(seen.size(), 102u);
}

TEST(Edt, RejectsBadInput) {
  std::vector<uint8_t> inside(8, 1);
  EXPECT_THROW(euclidean_distance_mm(inside, {2, 2, 3}, {1, 1, 1}), InputError);
  EXPECT_THROW(euclidean_distance_mm(inside, {2, 2, 2}, {1, 0, 1}), InputError);
  EXPECT_THROW(euclidean_distance_mm(inside, {2, -2, 2}, {1, 1, 1}), InputError);
  EXPECT_THROW(euclidean_distance_mm(inside, {2, 2, 2}, {1, NAN, 1}), InputError);
}

TEST(Edt, TransparentSpaceFieldCountsClampedValuesUpToTheLimit) {
  Volume v;
  v.dims = {6, 5, 4};
  v.spacing_mm = {0.8, 0.6, 1.1};
  v.hu.assign(v.voxel_count(), -1000);
  v.hu[v.index(2, 2, 1)] = -600;   // transparent up to -600 inclusive
  v.hu[v.index(4, 1, 2)] = -599;   // visible
  v.hu[v.index(0, 0, 0)] = -3000;  // below the 12-bit floor: reads as -1024, transparent
  v.hu[v.index(5, 4, 3)] = 2000;
  const DistanceField f = transparent_space_field(v, -600);
  EXPECT_EQ(f.kind, "transparent");
  EXPECT_EQ(f.lumen_max_hu, -600);
  EXPECT_EQ(f.dims, v.dims);
  EXPECT_EQ(f.spacing_mm, v.spacing_mm);
  EXPECT_GT(f.at(2, 2, 1), 0.0f);
  EXPECT_GT(f.at(0, 0, 0), 0.0f);
  EXPECT_EQ(f.at(4, 1, 2), 0.0f);
  EXPECT_EQ(f.at(5, 4, 3), 0.0f);
  std::vector<uint8_t> inside(v.voxel_count());
  for (size_t i = 0; i < inside.size(); ++i) inside[i] = v.hu[i] <= -600 ? 1 : 0;
  const std::vector<float> expect = brute_force(inside, v.dims, v.spacing_mm);
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_NEAR(f.ds_mm[i], expect[i], 1e-5);
}

}  // namespace
}  // namespace leapcast
