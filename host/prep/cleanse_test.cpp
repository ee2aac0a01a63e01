#include "leapcast/prep/cleanse.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/segment.hpp"

namespace leapcast::prep {
namespace {

// A tube of air along z in wall tissue, with a pool of tagged fluid filling it below y = level,
// each voxel the mean of 4x4x4 point samples so the boundaries have partial-volume ramps like a
// scan's, plus Gaussian noise. With fluid = false the same tube without the pool (and the same
// noise): what cleansing should give.
Volume pool_tube(bool fluid, double noise_hu = 0.0, double level_y = 17.3) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  Volume v;
  v.dims = {40, 40, 20};
  v.hu.resize(v.voxel_count());
  const double cx = 19.5, cy = 19.5, radius = 13.0;
  for (int z = 0; z < v.dims.z; ++z) {
    for (int y = 0; y < v.dims.y; ++y) {
      for (int x = 0; x < v.dims.x; ++x) {
        double sum = 0.0;
        for (int k = 0; k < 64; ++k) {
          const double px = x - 0.375 + 0.25 * (k % 4), py = y - 0.375 + 0.25 * (k / 4 % 4);
          const bool lumen = std::hypot(px - cx, py - cy) < radius;
          sum += !lumen ? 45.0 : (fluid && py < level_y ? 550.0 : -1000.0);
        }
        v.hu[v.index(x, y, z)] =
            static_cast<int16_t>(std::lround(sum / 64.0 + noise_hu * noise(rng)));
      }
    }
  }
  return v;
}

TEST(Cleanse, TheWallUnderTheFluidKeepsItsRampAndTheLevelLeavesNoSurface) {
  const Volume dirty = pool_tube(true), clean = pool_tube(false);
  CleanseStats st;
  const Volume out = cleanse_volume(dirty, {}, &st);
  EXPECT_GT(st.fluid_voxels, 1000u);
  EXPECT_GT(st.level_voxels, 20u);
  EXPECT_GT(st.unmixed_voxels, 50u);
  size_t false_surface = 0, wall_checked = 0;
  int wall_error = 0;
  for (int z = 0; z < out.dims.z; ++z) {
    for (int y = 0; y < out.dims.y; ++y) {
      for (int x = 0; x < out.dims.x; ++x) {
        const size_t i = out.index(x, y, z);
        // Inside the clean tube nothing may be visible to the wall TF (transparent to -600 HU).
        if (clean.hu[i] < -900 && out.hu[i] >= -600) ++false_surface;
        // The wall's ramp under the pool, away from where the level meets the wall, is the
        // ramp of the clean tube: the unmixing is exact for two materials, up to rounding.
        if (y < 13 && clean.hu[i] > -1000 && clean.hu[i] < 45) {
          ++wall_checked;
          wall_error = std::max(wall_error, std::abs(out.hu[i] - clean.hu[i]));
          if (std::abs(out.hu[i] - clean.hu[i]) > 2)
            printf("DBG %d %d %d dirty %d clean %d out %d\n", x, y, z, dirty.hu[i], clean.hu[i],
                   out.hu[i]);
        }
      }
    }
  }
  EXPECT_EQ(false_surface, 0u);
  EXPECT_GT(wall_checked, 100u);
  EXPECT_LE(wall_error, 2);
}

TEST(Cleanse, ScannerNoiseLeavesNoFalseSurface) {
  const Volume dirty = pool_tube(true, 15.0), clean = pool_tube(false, 15.0);
  const Volume out = cleanse_volume(dirty);
  size_t false_surface = 0, interior = 0;
  for (size_t i = 0; i < out.hu.size(); ++i) {
    if (clean.hu[i] >= -900) continue;
    ++interior;
    false_surface += out.hu[i] >= -600;
  }
  EXPECT_GT(interior, 5000u);
  EXPECT_EQ(false_surface, 0u);
}

TEST(Cleanse, TheLumenAndDsReachThroughThePool) {
  const Volume dirty = pool_tube(true), clean = pool_tube(false);
  const size_t before = segment_lumen(dirty).stats.voxels;
  const size_t after = segment_lumen(cleanse_volume(dirty)).stats.voxels;
  const size_t truth = segment_lumen(clean).stats.voxels;
  EXPECT_LT(before, truth * 3 / 4);
  EXPECT_NEAR(double(after), double(truth), 0.02 * double(truth));
  // Ds is built from the cleansed lumen, so it is positive in the pool.
  const Volume out = cleanse_volume(dirty);
  const DistanceField ds = lumen_distance_field(out, segment_lumen(out));
  EXPECT_GT(ds.ds_mm[out.index(20, 10, 10)], 2.0f);
}

TEST(Cleanse, AVolumeWithoutFluidComesBackUnchanged) {
  const Volume clean = pool_tube(false);
  CleanseStats st;
  const Volume out = cleanse_volume(clean, {}, &st);
  EXPECT_EQ(out.hu, clean.hu);
  EXPECT_EQ(st.fluid_voxels + st.level_voxels + st.unmixed_voxels, 0u);
}

TEST(Cleanse, BoneAwayFromTheLumenIsNotFluid) {
  Volume v = pool_tube(false);
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 6; ++x) v.hu[v.index(x, y, z)] = 900;
  EXPECT_EQ(cleanse_volume(v).hu, v.hu);
}

TEST(Cleanse, BadOptionsNameTheField) {
  const Volume v = pool_tube(true);
  CleanseOptions o;
  o.fluid_hu = 40;
  EXPECT_THROW(
      {
        try {
          cleanse_volume(v, o);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("fluid_hu"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  o = {};
  o.rim_voxels = 0;
  EXPECT_THROW(cleanse_volume(v, o), InputError);
  o = {};
  o.tissue_hu = -800;
  EXPECT_THROW(cleanse_volume(v, o), InputError);
}

}  // namespace
}  // namespace leapcast::prep

namespace leapcast::prep {
namespace {

// The colon phantom with its pool against the same phantom with the pool left as air, seen
// through the wall TF (visible from -600 HU): what cleansing leaves visible where the phantom
// without the pool is clearly lumen (below -800 HU), and what it removes where that one is
// clearly wall (above -400 HU). Near -600 the wall's ramp may move by its noise: not counted.
TEST(Cleanse, TheColonPhantomsPoolCleansesToThePhantomWithoutIt) {
  PhantomOptions po;
  po.kind = "colon";
  po.dims = {160, 160, 128};
  const Volume dirty = make_phantom(po).volume;
  po.tagged_fluid = false;
  const Volume clean = make_phantom(po).volume;
  CleanseStats st;
  const Volume out = cleanse_volume(dirty, {}, &st);
  size_t changed = 0, false_surface = 0, holes = 0, visible_before = 0;
  for (size_t i = 0; i < out.hu.size(); ++i) {
    changed += dirty.hu[i] != clean.hu[i];
    const bool lumen = clean.hu[i]<-800, wall = clean.hu[i]> - 400;
    visible_before += dirty.hu[i] >= -600 && lumen;
    false_surface += out.hu[i] >= -600 && lumen;
    holes += out.hu[i] < -600 && wall;
  }
  std::printf(
      "pool %zu voxels (fluid %d HU), %zu at the level, %zu unmixed; %zu voxels differ "
      "from the phantom without the pool; visible where they should not be: %zu before "
      "cleansing, %zu after; removed where visible: %zu\n",
      st.fluid_voxels, st.fluid_hu, st.level_voxels, st.unmixed_voxels, changed, visible_before,
      false_surface, holes);
  EXPECT_GT(st.fluid_voxels, 1000u);
  EXPECT_NEAR(st.fluid_hu, 550, 5);
  EXPECT_LE(false_surface, visible_before / 50);
  EXPECT_LE(holes, visible_before / 50);
}

}  // namespace
}  // namespace leapcast::prep
