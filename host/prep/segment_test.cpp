#include "leapcast/prep/segment.hpp"

#include <filesystem>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"

namespace leapcast::prep {
namespace {

Volume block(glm::ivec3 dims, int16_t hu) {
  Volume v;
  v.dims = dims;
  v.spacing_mm = {0.8, 0.8, 1.5};
  v.hu.assign(v.voxel_count(), hu);
  return v;
}

void fill_box(Volume& v, glm::ivec3 lo, glm::ivec3 hi, int16_t hu) {
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) v.hu[v.index(x, y, z)] = hu;
}

uint8_t mask_at(const Volume& v, const std::vector<uint8_t>& mask, const glm::dvec3& mm) {
  const glm::ivec3 i = glm::ivec3(glm::round(v.index_of_world(mm)));
  return mask[v.index(i.x, i.y, i.z)];
}

TEST(AirComponents, SixConnectedWithBorderFlags) {
  Volume v = block({12, 10, 8}, 40);
  fill_box(v, {0, 0, 0}, {11, 1, 7}, -1000);  // outside air along the y=0 face
  fill_box(v, {3, 4, 2}, {5, 6, 4}, -1000);   // 27-voxel enclosed pocket
  fill_box(v, {8, 4, 2}, {9, 5, 7}, -1000);   // 24-voxel tube leaving through the top slice
  v.hu[v.index(6, 7, 5)] = -1000;             // touches the pocket's corner only diagonally
  v.hu[v.index(7, 7, 6)] = -1000;
  const std::vector<AirComponent> c = air_components(v, -700);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].voxels, 12u * 2u * 8u);
  EXPECT_TRUE(c[0].touches_xy_border);
  EXPECT_EQ(c[1].voxels, 27u);
  EXPECT_FALSE(c[1].touches_xy_border);
  EXPECT_EQ(c[1].bbox_min, glm::ivec3(3, 4, 2));
  EXPECT_EQ(c[1].bbox_max, glm::ivec3(5, 6, 4));
  EXPECT_EQ(c[2].voxels, 24u);
  EXPECT_TRUE(c[2].touches_z_max);
  EXPECT_FALSE(c[2].touches_z_min);
  EXPECT_EQ(c[3].voxels, 1u);
  EXPECT_EQ(c[4].voxels, 1u);
  EXPECT_EQ(c[3].first_voxel, glm::ivec3(6, 7, 5));
}

TEST(SegmentLumen, TargetsAndSeeds) {
  Volume v = block({12, 10, 8}, 40);
  fill_box(v, {0, 0, 0}, {11, 1, 7}, -1000);
  fill_box(v, {3, 4, 2}, {5, 6, 4}, -1000);
  fill_box(v, {8, 4, 2}, {9, 5, 7}, -950);
  v.hu[v.index(4, 5, 3)] = -720;
  LumenSegmentation enclosed = segment_lumen(v);
  EXPECT_EQ(enclosed.stats.voxels, 27u);
  EXPECT_EQ(enclosed.stats.max_hu, -720);
  EXPECT_EQ(enclosed.stats.components, 3u);
  EXPECT_EQ(enclosed.stats.enclosed_components, 2u);
  EXPECT_EQ(enclosed.mask[v.index(4, 5, 3)], 1);
  EXPECT_EQ(enclosed.mask[v.index(8, 4, 2)], 0);

  LumenOptions airway;
  airway.target = LumenTarget::kAirway;
  const LumenSegmentation top = segment_lumen(v, airway);
  EXPECT_EQ(top.stats.voxels, 24u);
  EXPECT_EQ(top.stats.max_hu, -950);

  LumenOptions seeded;
  seeded.seed = glm::ivec3{9, 5, 7};
  EXPECT_EQ(segment_lumen(v, seeded).stats.voxels, 24u);
  seeded.seed = glm::ivec3{0, 0, 0};  // a seed may even pick the outside air
  EXPECT_EQ(segment_lumen(v, seeded).stats.voxels, 192u);
  seeded.seed = glm::ivec3{6, 6, 6};
  EXPECT_THROW(segment_lumen(v, seeded), InputError);
  seeded.seed = glm::ivec3{12, 0, 0};
  EXPECT_THROW(segment_lumen(v, seeded), InputError);

  Volume solid = block({6, 6, 6}, 40);
  fill_box(solid, {0, 0, 0}, {5, 5, 0}, -1000);
  EXPECT_THROW(segment_lumen(solid), InputError);
  LumenOptions bad;
  bad.threshold_hu = -2000;
  EXPECT_THROW(segment_lumen(v, bad), InputError);
}

TEST(SegmentLumen, DistanceFieldCarriesTheLumenMaximum) {
  Volume v = block({16, 16, 16}, 40);
  fill_box(v, {2, 2, 2}, {13, 13, 13}, -1000);
  v.hu[v.index(7, 7, 7)] = -703;
  const LumenSegmentation s = segment_lumen(v);
  const DistanceField f = lumen_distance_field(v, s);
  EXPECT_EQ(f.kind, "lumen");
  EXPECT_EQ(f.lumen_max_hu, -703);
  EXPECT_EQ(f.lumen_threshold_hu, -700);
  EXPECT_EQ(f.dims, v.dims);
  EXPECT_FLOAT_EQ(f.at(2, 7, 7), 0.8f);
  EXPECT_FLOAT_EQ(f.at(7, 7, 2), 1.5f);
  EXPECT_EQ(f.at(1, 7, 7), 0.0f);
  LumenSegmentation wrong = s;
  wrong.mask.pop_back();
  EXPECT_THROW(lumen_distance_field(v, wrong), InputError);
}

TEST(SegmentLumen, PipeLumenIsTheInsideOfThePipe) {
  PhantomOptions o;
  o.kind = "pipe";
  o.dims = {96, 96, 64};
  const Phantom p = make_phantom(o);
  const LumenSegmentation s = segment_lumen(p.volume);
  std::printf("pipe 96x96x64: lumen %zu voxels, max HU %d, %zu components\n", s.stats.voxels,
              s.stats.max_hu, s.stats.components);
  EXPECT_LE(s.stats.max_hu, -701);
  EXPECT_EQ(s.mask[0], 0);  // the outside air
  for (const glm::dvec3& q : p.lumen_path_mm) ASSERT_EQ(mask_at(p.volume, s.mask, q), 1);
  for (const PhantomPolyp& pp : p.polyps) EXPECT_EQ(mask_at(p.volume, s.mask, pp.centre_mm), 0);
  // The lumen is the cylinder between the caps, up to the partial-volume ramp at its surface.
  const double r = p.sidecar.at("pipe").at("inner_radius_mm");
  const double z0 = p.sidecar.at("pipe").at("lumen_z_mm")[0],
               z1 = p.sidecar.at("pipe").at("lumen_z_mm")[1];
  const double ramp = p.sidecar.at("partial_volume_ramp_mm");
  const double voxel = 0.5 * 0.5 * 1.0;
  const double low = M_PI * (r - ramp / 2) * (r - ramp / 2) * (z1 - z0 - ramp) / voxel;
  const double high = M_PI * (r + ramp / 2) * (r + ramp / 2) * (z1 - z0 + ramp) / voxel;
  EXPECT_GT(static_cast<double>(s.stats.voxels), low);
  EXPECT_LT(static_cast<double>(s.stats.voxels), high);
}

TEST(SegmentLumen, ColonLumenExcludesOutsideAirPocketsAndFluid) {
  PhantomOptions o;
  o.kind = "colon";
  o.dims = {128, 128, 112};
  const Phantom p = make_phantom(o);
  const LumenSegmentation s = segment_lumen(p.volume);
  std::printf("colon 128x128x112: lumen %zu voxels, max HU %d, %zu components (%zu enclosed)\n",
              s.stats.voxels, s.stats.max_hu, s.stats.components, s.stats.enclosed_components);
  EXPECT_LE(s.stats.max_hu, -701);
  EXPECT_EQ(s.mask[0], 0);
  for (const glm::dvec3& q : p.lumen_path_mm) ASSERT_EQ(mask_at(p.volume, s.mask, q), 1);
  for (const auto& g : p.sidecar.at("gas_pockets")) {
    const glm::dvec3 c{g.at("centre_mm")[0], g.at("centre_mm")[1], g.at("centre_mm")[2]};
    EXPECT_EQ(mask_at(p.volume, s.mask, c), 0);
  }
  size_t fluid_outside = 0, fluid_total = 0;
  for (size_t i = 0; i < s.mask.size(); ++i) {
    if (p.volume.hu[i] > 300 && p.volume.hu[i] < 800) {
      ++fluid_total;
      fluid_outside += s.mask[i] == 0;
    }
  }
  EXPECT_GT(fluid_total, 100u);
  EXPECT_EQ(fluid_outside, fluid_total);
  EXPECT_GE(s.stats.enclosed_components, 1u + p.sidecar.at("gas_pockets").size());
}

std::filesystem::path chest_dir() {
  return std::filesystem::path(LEAPCAST_DATA_DIR) / "chest_ct_dicom";
}

TEST(SegmentLumen, ChestCtTracheaAndLungs) {
  if (!std::filesystem::is_directory(chest_dir())) GTEST_SKIP() << "no " << chest_dir();
  const Volume v = io::read_volume(chest_dir().string());
  const LumenSegmentation airway = segment_lumen(v, airway_options());
  std::printf("chest airway (HU < -900): %zu voxels, bbox %d..%d %d..%d %d..%d, max HU %d\n",
              airway.stats.voxels, airway.stats.bbox_min.x, airway.stats.bbox_max.x,
              airway.stats.bbox_min.y, airway.stats.bbox_max.y, airway.stats.bbox_min.z,
              airway.stats.bbox_max.z, airway.stats.max_hu);
  // The data README: about 21,000 voxels in bbox x 193..312, y 205..260, z 46..140, open at the
  // top slice, with voxel (255, 217, 135) inside.
  EXPECT_GT(airway.stats.voxels, 15000u);
  EXPECT_LT(airway.stats.voxels, 30000u);
  EXPECT_GE(airway.stats.bbox_min.x, 193 - 3);
  EXPECT_LE(airway.stats.bbox_max.x, 312 + 3);
  EXPECT_GE(airway.stats.bbox_min.y, 205 - 3);
  EXPECT_LE(airway.stats.bbox_max.y, 260 + 3);
  EXPECT_GE(airway.stats.bbox_min.z, 46 - 3);
  EXPECT_EQ(airway.stats.bbox_max.z, v.dims.z - 1);
  EXPECT_EQ(airway.mask[v.index(255, 217, 135)], 1);
  EXPECT_LE(airway.stats.max_hu, -901);

  LumenOptions lungs;
  lungs.threshold_hu = -500;
  const LumenSegmentation both = segment_lumen(v, lungs);
  std::printf("chest lungs+airways (HU < -500): %zu voxels\n", both.stats.voxels);
  EXPECT_GT(both.stats.voxels, 2000000u);
  EXPECT_LT(both.stats.voxels, 3500000u);
  EXPECT_EQ(both.mask[v.index(255, 217, 135)], 1);
  EXPECT_EQ(both.mask[0], 0);
  const LumenSegmentation standard = segment_lumen(v);
  std::printf("chest default (HU < -700): %zu voxels, max HU %d\n", standard.stats.voxels,
              standard.stats.max_hu);
  EXPECT_EQ(standard.mask[v.index(255, 217, 135)], 1);
  EXPECT_LE(standard.stats.max_hu, -701);
}

}  // namespace
}  // namespace leapcast::prep
