#include "leapcast/nav/centerline.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "leapcast/io/volume_io.hpp"
#include "leapcast/nav/grid.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"

namespace leapcast::nav {
namespace {

struct Prepared {
  Volume volume;
  DistanceField field;
  std::vector<glm::dvec3> truth;
};

Prepared phantom(const std::string& kind, glm::ivec3 dims) {
  prep::PhantomOptions po;
  po.kind = kind;
  po.dims = dims;
  prep::Phantom p = prep::make_phantom(po);
  prep::PrepResult r = prep::prepare(p.volume);
  return {std::move(p.volume), std::move(r.field), p.lumen_path_mm};
}

// Every point, and points every quarter voxel along every segment, lie in lumen voxels, and every
// point keeps the clearance.
void expect_inside(const Centerline& c, const DistanceField& f, glm::dvec3 origin, double need) {
  const GridView g = view_of(f, origin);
  ASSERT_GE(c.points_mm.size(), 2u);
  EXPECT_GE(c.min_clearance_mm, need);
  const double q = 0.25 * std::min({f.spacing_mm.x, f.spacing_mm.y, f.spacing_mm.z});
  for (size_t i = 0; i < c.points_mm.size(); ++i) {
    EXPECT_GE(g.sample(c.points_mm[i]), need) << "point " << i;
    if (i == 0) continue;
    const glm::dvec3 a = c.points_mm[i - 1], b = c.points_mm[i];
    const int n = std::max(1, int(glm::length(b - a) / q));
    for (int k = 0; k <= n; ++k) {
      const glm::ivec3 v = g.nearest_voxel(a + (b - a) * (double(k) / n));
      ASSERT_TRUE(g.contains(v));
      ASSERT_GT(f.at(v.x, v.y, v.z), 0.0f) << "segment " << i << " leaves the lumen";
    }
  }
}

// Mean distance from each ground-truth vertex to the nearest centerline point.
double mean_deviation(const std::vector<glm::dvec3>& truth, const Centerline& c) {
  double sum = 0.0;
  for (const glm::dvec3& t : truth) {
    double best = INFINITY;
    for (const glm::dvec3& p : c.points_mm) best = std::min(best, glm::length(p - t));
    sum += best;
  }
  return sum / double(truth.size());
}

TEST(Centerline, ColonFollowsTheLumenWithClearance) {
  const Prepared p = phantom("colon", {160, 160, 128});
  CenterlineOptions o;
  o.min_clearance_mm = 2.0;
  const Centerline c = extract_centerline(p.field, p.volume.origin_mm, o);
  expect_inside(c, p.field, p.volume.origin_mm, o.min_clearance_mm);
  // Evenly resampled.
  for (size_t i = 1; i < c.points_mm.size(); ++i) {
    EXPECT_NEAR(glm::length(c.points_mm[i] - c.points_mm[i - 1]),
                c.length_mm / double(c.points_mm.size() - 1), 0.35);
  }
  // The automatic endpoints span the colon: the path is at least 80 % of the true one and runs
  // close to the true centre line on average.
  double truth_len = 0.0;
  for (size_t i = 1; i < p.truth.size(); ++i) truth_len += glm::length(p.truth[i] - p.truth[i - 1]);
  EXPECT_GT(c.length_mm, 0.8 * truth_len);
  EXPECT_LT(mean_deviation(p.truth, c), 4.0);
}

TEST(Centerline, PipeWithGivenEndpoints) {
  const Prepared p = phantom("pipe", {192, 192, 64});
  CenterlineOptions o;
  o.min_clearance_mm = 2.0;
  const glm::dvec3 a = p.truth.front(), b = p.truth.back();
  o.start_mm = a + 0.2 * (b - a);
  o.end_mm = a + 0.8 * (b - a);
  const Centerline c = extract_centerline(p.field, p.volume.origin_mm, o);
  expect_inside(c, p.field, p.volume.origin_mm, o.min_clearance_mm);
  EXPECT_LT(glm::length(c.points_mm.front() - *o.start_mm), 1.0);
  EXPECT_LT(glm::length(c.points_mm.back() - *o.end_mm), 1.0);
  EXPECT_NEAR(c.length_mm, 0.6 * glm::length(b - a), 2.0);
  // A straight pipe's centerline is its axis.
  const glm::dvec3 axis = glm::normalize(b - a);
  for (const glm::dvec3& q : c.points_mm) {
    const glm::dvec3 off = (q - a) - glm::dot(q - a, axis) * axis;
    EXPECT_LT(glm::length(off), 1.0);
  }
}

TEST(Centerline, RejectsImpossibleClearance) {
  const Prepared p = phantom("pipe", {96, 96, 64});
  CenterlineOptions o;
  o.min_clearance_mm = 500.0;
  EXPECT_THROW(extract_centerline(p.field, p.volume.origin_mm, o), InputError);
}

TEST(Centerline, ChestCtAirway) {
  const std::filesystem::path dir = std::filesystem::path(LEAPCAST_DATA_DIR) / "chest_ct_dicom";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no chest CT at " << dir;
  const Volume vol = io::read_volume(dir.string());
  prep::PrepOptions po;
  po.lumen = prep::airway_options();
  const prep::PrepResult r = prep::prepare(vol, po);
  CenterlineOptions o;
  o.min_clearance_mm = 1.0;
  const Centerline c = extract_centerline(r.field, vol.origin_mm, o);
  expect_inside(c, r.field, vol.origin_mm, o.min_clearance_mm);
  EXPECT_GT(c.length_mm, 50.0);  // from bronchus to bronchus through the carina
}

}  // namespace
}  // namespace leapcast::nav
