// The image files keep a frame's bytes: premultiplied RGBA through a straight-alpha format and
// back is the identity.
#include "leapcast/imageio/image_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace {

// Every premultiplied (colour, alpha) pair with colour <= alpha, in all three channels.
leapcast::Image every_premultiplied_pair() {
  leapcast::Image img(257, 256);
  for (int a = 0; a < 256; ++a) {
    for (int c = 0; c <= 256; ++c) {
      uint8_t* p = img.pixel(c, a);
      const int v = std::min(c, a);
      p[0] = static_cast<uint8_t>(v);
      p[1] = static_cast<uint8_t>(a - v);
      p[2] = static_cast<uint8_t>(v / 2);
      p[3] = static_cast<uint8_t>(a);
    }
  }
  return img;
}

class ImageFile : public ::testing::TestWithParam<std::string> {};

TEST_P(ImageFile, RoundTripKeepsEveryPremultipliedByte) {
  const auto path =
      std::filesystem::temp_directory_path() / ("leapcast_image_file_test." + GetParam());
  const leapcast::Image img = every_premultiplied_pair();
  leapcast::imageio::write_image(img, path.string());
  const leapcast::Image back = leapcast::imageio::read_image(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  size_t differ = 0;
  for (size_t i = 0; i < img.rgba.size(); ++i) differ += img.rgba[i] != back.rgba[i];
  EXPECT_EQ(differ, 0u) << "of " << img.rgba.size() << " bytes";
}

INSTANTIATE_TEST_SUITE_P(Formats, ImageFile, ::testing::Values("png", "tif", "exr"));

}  // namespace
