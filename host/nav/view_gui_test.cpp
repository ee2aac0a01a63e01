// The viewer under Xvfb: a scripted session (steer, switch TF and leap mode, drag) ends in a
// screenshot that must show the lit wall (the TF key cycles through every preset back to "wall"),
// not a blank or uniform window.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "leapcast/imageio/image_file.hpp"

namespace {

namespace fs = std::filesystem;

int run(const std::string& cmd) {
  return std::system(cmd.c_str());
}

TEST(ViewGui, ScriptedSessionUnderXvfbShowsTheWall) {
  const fs::path dir = fs::temp_directory_path() / "leapcast_view_gui_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = LEAPCAST_BIN;
  ASSERT_EQ(run(bin + " phantom colon --size 160x160x128 -o " + dir.string() + " > /dev/null"), 0);
  {
    std::ofstream s(dir / "script.txt");
    s << "key w 10\npress h\nkey left 5\npress t\npress t\npress t\npress t\npress l\ndrag 40 -20 "
         "6\n"
         "press h\n"
         "key w 10\nwait 30\n";
  }
  const fs::path shot = dir / "shot.png";
  const std::string cmd = "xvfb-run -a -s '-screen 0 800x600x24' " + bin + " view " +
                          (dir / "scene.json").string() + " --size 320x240 --script " +
                          (dir / "script.txt").string() + " --screenshot-at 40 --screenshot " +
                          shot.string() + " --max-frames 45";
  ASSERT_EQ(run(cmd), 0) << cmd;
  ASSERT_TRUE(fs::exists(shot));
  const leapcast::Image img = leapcast::imageio::read_image(shot.string());
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  size_t lit = 0;
  int lo = 255, hi = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      const int v = (p[0] + p[1] + p[2]) / 3;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      if (v > 20) ++lit;
    }
  EXPECT_GT(hi - lo, 60) << "uniform screenshot";
  EXPECT_GT(double(lit), 0.6 * img.width * img.height) << "the wall should fill most of the view";
}

}  // namespace
