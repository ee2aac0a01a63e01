#include "marching_cubes.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <unordered_map>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>

namespace leapcast::software {
namespace {

constexpr double kPi = 3.14159265358979323846;

Volume blank(glm::ivec3 dims, glm::dvec3 spacing = {1, 1, 1}, glm::dvec3 origin = {0, 0, 0}) {
  Volume v;
  v.dims = dims;
  v.spacing_mm = spacing;
  v.origin_mm = origin;
  v.hu.assign(v.voxel_count(), int16_t(Volume::kMinHu));
  return v;
}

void set12(Volume& v, int x, int y, int z, int value) {
  v.hu[v.index(x, y, z)] = int16_t(value + Volume::kMinHu);
}

// A field of 12-bit values that falls by `slope` per mm of the implicit distance f(p) (f < 0
// inside), so that its iso surface at `iso` is f = 0.
template <class F>
Volume implicit(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin, double iso, double slope,
                F f) {
  Volume v = blank(dims, spacing, origin);
  for (int z = 0; z < dims.z; ++z) {
    for (int y = 0; y < dims.y; ++y) {
      for (int x = 0; x < dims.x; ++x) {
        const glm::dvec3 p = v.world_of_index({x, y, z});
        const double s = std::clamp(std::round(iso - slope * f(p)), 0.0, 4095.0);
        set12(v, x, y, z, int(s));
      }
    }
  }
  return v;
}

// Trilinear value of the 12-bit field at a world position, reading 0 outside as the renderers do.
double trilinear(const Volume& v, glm::dvec3 world) {
  const glm::dvec3 q = v.index_of_world(world);
  const glm::ivec3 b(int(std::floor(q.x)), int(std::floor(q.y)), int(std::floor(q.z)));
  const glm::dvec3 f = q - glm::dvec3(b);
  double s = 0.0;
  for (int k = 0; k < 8; ++k) {
    const int x = b.x + (k & 1), y = b.y + ((k >> 1) & 1), z = b.z + ((k >> 2) & 1);
    const double w = ((k & 1) ? f.x : 1 - f.x) * (((k >> 1) & 1) ? f.y : 1 - f.y) *
                     (((k >> 2) & 1) ? f.z : 1 - f.z);
    if (v.contains(x, y, z)) s += w * double(voxel12(v.at(x, y, z)));
  }
  return s;
}

// Closed and consistently oriented: every directed edge occurs once and its reverse once, and no
// triangle repeats a vertex.
::testing::AssertionResult watertight(const SurfaceMesh& m) {
  std::unordered_map<uint64_t, int> directed;
  for (const glm::uvec3& t : m.triangles) {
    if (t.x == t.y || t.y == t.z || t.x == t.z) {
      return ::testing::AssertionFailure() << "degenerate triangle";
    }
    for (int j = 0; j < 3; ++j) {
      const uint64_t a = t[j], b = t[(j + 1) % 3];
      if (a >= m.vertices.size() || b >= m.vertices.size()) {
        return ::testing::AssertionFailure() << "index out of range";
      }
      ++directed[(a << 32) | b];
    }
  }
  for (const auto& [key, n] : directed) {
    const uint64_t rev = (key << 32) | (key >> 32);
    const auto it = directed.find(rev);
    if (n != 1 || it == directed.end() || it->second != 1) {
      return ::testing::AssertionFailure()
             << "edge " << (key >> 32) << "-" << (key & 0xFFFFFFFFu) << " used " << n
             << " times, reverse " << (it == directed.end() ? 0 : it->second) << " times";
    }
  }
  return ::testing::AssertionSuccess();
}

void expect_on_iso(const Volume& v, const SurfaceMesh& m, double iso) {
  double worst = 0.0;
  for (const glm::vec3& p : m.vertices) worst = std::max(worst, std::fabs(trilinear(v, p) - iso));
  EXPECT_LT(worst, 2e-3 * std::max(1.0, iso)) << "a vertex is off the iso surface";
}

TEST(MarchingCubes, CaseTableCountsForSimpleConfigurations) {
  EXPECT_EQ(marching_cubes_case_triangles(0), 0);
  EXPECT_EQ(marching_cubes_case_triangles(255), 0);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(marching_cubes_case_triangles(1 << k), 1) << "one corner in: " << k;
    EXPECT_EQ(marching_cubes_case_triangles(255 ^ (1 << k)), 1) << "one corner out: " << k;
  }
  EXPECT_EQ(marching_cubes_case_triangles(0b00000011), 2);  // an edge: a quad
  EXPECT_EQ(marching_cubes_case_triangles(0b00001111), 2);  // a face: a quad
  EXPECT_EQ(marching_cubes_case_triangles(0b00000111), 3);  // three corners of a face: pentagon
  EXPECT_EQ(marching_cubes_case_triangles(0b00001001), 2);  // diagonal on a face: two corners cut
  EXPECT_EQ(marching_cubes_case_triangles(0b10000001), 2);  // opposite corners: two corners cut
  EXPECT_EQ(marching_cubes_case_triangles(0b01101001), 4);  // tetrahedral four: four corners cut
}

TEST(MarchingCubes, SingleVoxelGivesAClosedOctahedron) {
  Volume v = blank({5, 5, 5});
  set12(v, 2, 2, 2, 1000);
  const SurfaceMesh m = extract_surface(v, 500.0);
  EXPECT_EQ(m.triangles.size(), 8u);
  EXPECT_EQ(m.vertices.size(), 6u);
  EXPECT_TRUE(watertight(m));
  // Vertices halfway along the six edges: an octahedron of "radius" 0.5 mm, volume 4/3 * 0.5^3.
  EXPECT_NEAR(m.signed_volume(), 4.0 / 3.0 * 0.125, 1e-6);
  expect_on_iso(v, m, 500.0);
}

TEST(MarchingCubes, AdjacentAndDiagonalPairs) {
  Volume adj = blank({6, 5, 5});
  set12(adj, 2, 2, 2, 1000);
  set12(adj, 3, 2, 2, 1000);
  const SurfaceMesh a = extract_surface(adj, 500.0);
  EXPECT_EQ(a.triangles.size(), 16u);
  EXPECT_EQ(a.vertices.size(), 10u);
  EXPECT_TRUE(watertight(a));
  // Diagonal neighbours on a face: the face rule separates them into two octahedra.
  Volume diag = blank({6, 6, 5});
  set12(diag, 2, 2, 2, 1000);
  set12(diag, 3, 3, 2, 1000);
  const SurfaceMesh d = extract_surface(diag, 500.0);
  EXPECT_EQ(d.triangles.size(), 16u);
  EXPECT_EQ(d.vertices.size(), 12u);
  EXPECT_TRUE(watertight(d));
  EXPECT_NEAR(d.signed_volume(), 2.0 * 4.0 / 3.0 * 0.125, 1e-6);
}

TEST(MarchingCubes, VolumeTouchingTheBorderIsClosedByTheSupportBox) {
  Volume v = blank({3, 3, 3});
  for (int16_t& h : v.hu) h = 2000;
  const SurfaceMesh m = extract_surface(v, 500.0);
  EXPECT_TRUE(watertight(m));
  // Iso 500 of the 0 -> 3024 ramp from the ring outside sits 1 - 500/3024 voxel beyond the outer
  // voxel centres; the corners are chamfered, so the volume lies between the two cubes.
  const double side = 2.0 + 2.0 * (1.0 - 500.0 / 3024.0);
  EXPECT_GT(m.signed_volume(), 8.0);
  EXPECT_LT(m.signed_volume(), side * side * side);
}

TEST(MarchingCubes, SphereAreaAndVolumeMatchTheAnalyticOnes) {
  const double r = 12.0, iso = 1000.0;
  const glm::dvec3 c(20.3, 19.7, 20.1);
  const Volume v = implicit({41, 41, 41}, {1, 1, 1}, {0, 0, 0}, iso, 100.0,
                            [&](glm::dvec3 p) { return glm::length(p - c) - r; });
  const SurfaceMesh m = extract_surface(v, iso);
  ASSERT_TRUE(watertight(m));
  expect_on_iso(v, m, iso);
  const double area = 4.0 * kPi * r * r, volume = 4.0 / 3.0 * kPi * r * r * r;
  // Chords of a curved surface: the mesh lies just inside it. Measured -0.40% volume and -0.21%
  // area (spheroid below: -0.42%, -0.22%); 1% bounds both with room for the 0.01-voxel rounding
  // of the field.
  EXPECT_NEAR(m.signed_volume() / volume, 1.0, 0.01);
  EXPECT_NEAR(m.area() / area, 1.0, 0.01);
  EXPECT_GT(m.signed_volume(), 0.0) << "normals must point out of the region above iso";
}

TEST(MarchingCubes, AnisotropicSpheroidMatchesTheAnalyticOnes) {
  // A prolate spheroid (a = b < c) on a grid of 0.7 x 0.8 x 1.25 mm, off the origin.
  const double a = 9.0, cz = 15.0, iso = 800.0;
  const glm::dvec3 origin(-30, 12, 100), centre(-30 + 14.1, 12 + 15.2, 100 + 25.3);
  const Volume v = implicit({41, 38, 41}, {0.7, 0.8, 1.25}, origin, iso, 150.0, [&](glm::dvec3 p) {
    const glm::dvec3 d = p - centre;
    // Signed distance is not needed, only a smooth function that is 0 on the surface and
    // roughly 1 per mm near it.
    return a * (std::sqrt(d.x * d.x / (a * a) + d.y * d.y / (a * a) + d.z * d.z / (cz * cz)) - 1.0);
  });
  const SurfaceMesh m = extract_surface(v, iso);
  ASSERT_TRUE(watertight(m));
  expect_on_iso(v, m, iso);
  const double e = std::sqrt(1.0 - a * a / (cz * cz));
  const double area = 2.0 * kPi * a * a * (1.0 + cz / (a * e) * std::asin(e));
  const double volume = 4.0 / 3.0 * kPi * a * a * cz;
  EXPECT_NEAR(m.signed_volume() / volume, 1.0, 0.01);
  EXPECT_NEAR(m.area() / area, 1.0, 0.01);
}

TEST(MarchingCubes, RandomVolumesAreWatertightAndOnTheIsoValue) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_int_distribution<int> dim(1, 9), val(0, 4095);
    Volume v = blank({dim(rng), dim(rng), dim(rng)}, {0.5, 1.0, 1.5});
    for (int16_t& h : v.hu) h = int16_t(val(rng) + Volume::kMinHu);
    const double iso = 300.5 + 100.0 * trial;
    const SurfaceMesh m = extract_surface(v, iso);
    EXPECT_TRUE(watertight(m)) << "trial " << trial;
    expect_on_iso(v, m, iso);
    if (!m.triangles.empty()) {
      EXPECT_GT(m.signed_volume(), 0.0) << "trial " << trial;
    }
  }
}

TEST(MarchingCubes, OutputDoesNotDependOnTheThreadCount) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> val(0, 2000);
  Volume v = blank({23, 17, 61});
  for (int16_t& h : v.hu) h = int16_t(val(rng) + Volume::kMinHu);
  SurfaceMesh one, two;
  tbb::task_arena(1).execute([&] { one = extract_surface(v, 1000.5); });
  tbb::task_arena(2).execute([&] { two = extract_surface(v, 1000.5); });
  ASSERT_GT(one.triangles.size(), 1000u);
  EXPECT_EQ(one.vertices, two.vertices);
  EXPECT_EQ(one.triangles, two.triangles);
}

TEST(MarchingCubes, RejectsANonFiniteIso) {
  const Volume v = blank({2, 2, 2});
  EXPECT_THROW(extract_surface(v, std::nan("")), InputError);
}

}  // namespace
}  // namespace leapcast::software
