#include "leapcast/nav/coverage.hpp"

#include <memory>

#include <gtest/gtest.h>

#include "leapcast/prep/prep.hpp"

namespace leapcast::nav {
namespace {

// A square tube (lumen cells x, y in [8, 39], z in [4, 91], 1 mm voxels) with a fold: a 2-voxel
// plate across it at z = 50..51 with a 12 x 12 hole in the middle. Geometry in cell boundaries:
// the tube's half-width W = 16 mm, the hole's h = 6 mm, the plate's back face at z = 51.5.
struct FoldTube {
  std::shared_ptr<const DistanceField> ds;
  glm::dvec3 origin{0.0};
  static constexpr double kAxis = 23.5;
};

const FoldTube& fold_tube() {
  static const FoldTube t = [] {
    Volume v;
    v.dims = {48, 48, 96};
    v.hu.assign(v.voxel_count(), 40);
    for (int z = 4; z <= 91; ++z)
      for (int y = 8; y <= 39; ++y)
        for (int x = 8; x <= 39; ++x) {
          const bool plate = (z == 50 || z == 51) && !(x >= 18 && x <= 29 && y >= 18 && y <= 29);
          if (!plate) v.hu[v.index(x, y, z)] = -1000;
        }
    FoldTube out;
    out.ds = std::make_shared<DistanceField>(prep::prepare(v).field);
    return out;
  }();
  return t;
}

Camera axis_camera(double z, double dir) {
  Camera c;
  c.position = {FoldTube::kAxis, FoldTube::kAxis, z};
  c.look_at = c.position + glm::dvec3(0, 0, dir);
  c.up = {0, 1, 0};
  c.fov_y_deg = 90.0;
  return c;
}

double missed_area_near_fold(const std::vector<MissedRegion>& regions) {
  double a = 0.0;
  for (const MissedRegion& r : regions)
    if (r.centroid_mm.z > 50.0 && r.centroid_mm.z < 70.0) a += r.area_mm2;
  return a;
}

TEST(Coverage, WallAreaIsExactForAGridAlignedTube) {
  const FoldTube& t = fold_tube();
  const WallCoverage cov(t.ds, t.origin);
  // Tube sides 4 * 32 * 88, two end caps 32^2, the plate's faces 2 * (32^2 - 12^2) and the hole's
  // four inner sides 4 * 12 * 2, minus the tube sides the plate covers 4 * 32 * 2.
  const double expected =
      4 * 32 * 88 + 2 * 32 * 32 + 2 * (32 * 32 - 12 * 12) + 4 * 12 * 2 - 4 * 32 * 2;
  EXPECT_DOUBLE_EQ(cov.total_area_mm2(), expected);
  EXPECT_EQ(cov.seen_area_mm2(), 0.0);
}

TEST(Coverage, AreaHiddenBehindTheFoldMatchesTheAnalyticArea) {
  const FoldTube& t = fold_tube();
  WallCoverage cov(t.ds, t.origin);
  std::vector<Camera> forward;
  for (int z = 8; z <= 44; ++z) forward.push_back(axis_camera(z, +1.0));
  for (const Camera& c : forward) cov.add_view(c, 256, 256);

  // Looking down +z from the axis, a camera at zc sees the side walls behind the plate only from
  // z = zc + W (51.5 - zc) / h on; the last camera (zc = 44) sees the most, from z = 64. Hidden:
  // the plate's back face (32^2 - 12^2 = 880 mm^2) and a band 12.5 mm deep on all four sides
  // (4 * 32 * 12.5 = 1600 mm^2): 2480 mm^2. On the voxel faces the band is 12 or 13 faces deep,
  // so the measured area must lie within 5 % of the analytic value.
  const std::vector<MissedRegion> regions = cov.missed_regions(forward, 1.0);
  const double hidden = missed_area_near_fold(regions);
  EXPECT_NEAR(hidden, 2480.0, 0.05 * 2480.0);
  for (const MissedRegion& r : regions) {
    if (r.centroid_mm.z > 50.0 && r.centroid_mm.z < 70.0) {
      EXPECT_EQ(r.frame, -1) << "no forward camera can see behind the fold";
    }
  }
  const double one_way = cov.seen_fraction();
  EXPECT_GT(one_way, 0.5);
  EXPECT_LT(one_way, 1.0);

  // Retrograde: looking back from inside the pocket shows what the fold hid.
  std::vector<Camera> both = forward;
  for (int z = 88; z >= 56; --z) both.push_back(axis_camera(z, -1.0));
  for (size_t i = forward.size(); i < both.size(); ++i) cov.add_view(both[i], 256, 256);
  EXPECT_GT(cov.seen_fraction(), one_way);
  EXPECT_LT(missed_area_near_fold(cov.missed_regions(both, 1.0)), 0.05 * hidden);
}

TEST(Coverage, ViewpointIsFoundForRegionsThePathCanSee) {
  const FoldTube& t = fold_tube();
  WallCoverage cov(t.ds, t.origin);
  // One camera in the middle looking +z; the wall behind it is missed but visible from the path
  // (the same position looking the other way).
  const std::vector<Camera> path{axis_camera(30, +1.0), axis_camera(20, +1.0)};
  cov.add_view(path[0], 128, 128);
  const std::vector<MissedRegion> regions = cov.missed_regions(path, 10.0);
  ASSERT_FALSE(regions.empty());
  bool found = false;
  for (const MissedRegion& r : regions) {
    if (r.centroid_mm.z > 10.0 && r.centroid_mm.z < 40.0 && r.frame >= 0) {
      found = true;
      EXPECT_LT(glm::dot(r.look_dir, glm::dvec3(0, 0, 1)), 0.75);
      EXPECT_GT(r.distance_mm, 0.0);
    }
  }
  EXPECT_TRUE(found);
}

TEST(Coverage, OverviewMarksMissedWallRed) {
  const FoldTube& t = fold_tube();
  WallCoverage cov(t.ds, t.origin);
  cov.add_view(axis_camera(8, +1.0), 64, 64);
  const Image img = cov.overview(1);
  EXPECT_EQ(img.width, 48);
  EXPECT_EQ(img.height, 96);
  int red = 0, white = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      if (p[0] > 2 * p[1] && p[0] > 40) ++red;
      if (p[1] > 40 && p[0] < 2 * p[1]) ++white;
    }
  EXPECT_GT(red, 100);
  EXPECT_GT(white, 10);
}

}  // namespace
}  // namespace leapcast::nav
