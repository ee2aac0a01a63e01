// A whole frame on real data: from inside the trachea of the chest CT, the airway wall must show.
#include <gtest/gtest.h>

#include <filesystem>

#include <glm/geometric.hpp>

#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast {
namespace {

const std::string kChest = std::string(LEAPCAST_DATA_DIR) + "/chest_ct_dicom";

TEST(Trachea, RenderFromInsideShowsTheAirwayWall) {
  if (!std::filesystem::exists(kChest)) GTEST_SKIP() << "no " << kChest;
  auto volume = std::make_shared<const Volume>(io::read_volume(kChest));
  prep::PrepOptions opt;
  opt.lumen = prep::airway_options();
  const prep::PrepResult prep = prep::prepare(*volume, opt);
  // The trachea (README of the data): about 21,000 voxels below -900 HU, x 193..312, z 46..140.
  EXPECT_GT(prep.lumen.voxels, 10000u);
  EXPECT_LT(prep.lumen.voxels, 200000u);
  auto field = std::make_shared<const DistanceField>(prep.field);

  // The suggested camera must sit in the airway, clear of its wall.
  const glm::dvec3 ijk = volume->index_of_world(prep.camera.position);
  const glm::ivec3 v(glm::round(ijk));
  ASSERT_TRUE(volume->contains(v.x, v.y, v.z));
  EXPECT_GT(field->at(v.x, v.y, v.z), 2.0f) << "camera too close to the wall";
  EXPECT_LT(volume->at(v.x, v.y, v.z), -900);

  Frame frames[2];
  for (int m = 0; m < 2; ++m) {
    auto r = make_renderer("software");
    r->set_volume(volume);
    r->set_distance_field(field);
    r->set_transfer_function(transfer_function_preset("wall"));
    r->set_lighting(Lighting{});
    Effects e;
    e.leap = m == 0 ? LeapMode::kPure : LeapMode::kLossless;
    r->set_effects(e);
    frames[m] = r->render(prep.camera, 64, 64);
  }
  EXPECT_EQ(frames[1].stats.leap_status, "valid");
  EXPECT_EQ(frames[0].image.rgba, frames[1].image.rgba) << "leap differs from pure on real data";
  EXPECT_GT(frames[1].stats.leaps, 0u);

  // Looking down a tube, the wall fills the view: nearly every ray meets it, and the picture
  // has structure (shading varies), not a flat colour.
  const Image& img = frames[1].image;
  size_t opaque = 0;
  int lo = 255, hi = 0;
  for (int i = 0; i < img.width * img.height; ++i) {
    const uint8_t* p = &img.rgba[size_t(i) * 4];
    if (p[3] > 200) ++opaque;
    lo = std::min<int>(lo, p[0]);
    hi = std::max<int>(hi, p[0]);
  }
  EXPECT_GT(double(opaque) / double(img.width * img.height), 0.8);
  EXPECT_GT(hi - lo, 40);
  EXPECT_GT(frames[1].stats.rays_hit, frames[1].stats.rays * 8 / 10);
}

}  // namespace
}  // namespace leapcast
