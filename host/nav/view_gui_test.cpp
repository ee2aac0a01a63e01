// The viewer under Xvfb: a scripted session (steer, switch TF and leap mode, drag) ends in a
// screenshot that must show the lit wall (the TF key cycles through every preset back to "wall"),
// not a blank or uniform window.
#include <cmath>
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
  // The reading layout: the 320x240 view, the TF panel (96 high) under it, the slices beside.
  ASSERT_EQ(img.width, 320 + (240 + 96) / 3);
  ASSERT_EQ(img.height, 240 + 96);
  size_t lit = 0;
  int lo = 255, hi = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const uint8_t* p = img.pixel(x, y);
      const int v = (p[0] + p[1] + p[2]) / 3;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      if (v > 20) ++lit;
    }
  EXPECT_GT(hi - lo, 60) << "uniform screenshot";
  EXPECT_GT(double(lit), 0.6 * 320 * 240) << "the wall should fill most of the view";
}

// Columns of the TF panel's threshold line (cyan), and the centre of the axial slice's camera dot
// (yellow), in a screenshot of the reading layout at --size 320x240.
int threshold_column(const leapcast::Image& img) {
  for (int x = 0; x < 320; ++x) {
    int cyan = 0;
    for (int y = 240 + 14; y < 240 + 96 - 7; ++y) {
      const uint8_t* p = img.pixel(x, y);
      cyan += p[0] == 0x40 && p[1] == 0xe0 && p[2] == 0xff;
    }
    if (cyan > 40) return x;
  }
  return -1;
}

std::pair<double, double> axial_dot(const leapcast::Image& img) {
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < 112; ++y)
    for (int x = 320; x < img.width; ++x) {
      const uint8_t* p = img.pixel(x, y);
      if (p[0] == 0xff && p[1] == 0xe0 && p[2] == 0x40) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  return {n > 0 ? sx / n : -1.0, n > 0 ? sy / n : -1.0};
}

// The reading tool: dragging in the TF panel moves the opacity ramp (the threshold line and the
// image follow), and clicking the axial slice moves the camera there (its dot follows).
TEST(ViewGui, DraggingTheTfAndClickingASliceUnderXvfb) {
  const fs::path dir = fs::temp_directory_path() / "leapcast_view_reading_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = LEAPCAST_BIN;
  ASSERT_EQ(run(bin + " phantom colon --size 160x160x128 -o " + dir.string() + " > /dev/null"), 0);
  const fs::path a = dir / "a.png", b = dir / "b.png", c = dir / "c.png";
  {
    std::ofstream s(dir / "script.txt");
    s << "wait 3\nshot " << a.string() << "\ndrag 60 0 6 100 290\nwait 2\nshot " << b.string()
      << "\nclick 360 50\nwait 2\nshot " << c.string() << "\n";
  }
  const std::string cmd = "xvfb-run -a -s '-screen 0 800x600x24' " + bin + " view " +
                          (dir / "scene.json").string() + " --size 320x240 --script " +
                          (dir / "script.txt").string() + " --max-frames 24 > /dev/null";
  ASSERT_EQ(run(cmd), 0) << cmd;
  const leapcast::Image ia = leapcast::imageio::read_image(a.string());
  const leapcast::Image ib = leapcast::imageio::read_image(b.string());
  const leapcast::Image ic = leapcast::imageio::read_image(c.string());
  const int ta = threshold_column(ia), tb = threshold_column(ib);
  ASSERT_GE(ta, 0);
  ASSERT_GE(tb, 0);
  EXPECT_GT(tb, ta + 40) << "the threshold line follows a 60 px drag to the right";
  size_t changed = 0;
  for (int y = 60; y < 240; ++y)
    for (int x = 0; x < 320; ++x) changed += ia.pixel(x, y)[0] != ib.pixel(x, y)[0];
  EXPECT_GT(changed, 1000u) << "a higher threshold shows a different wall";
  const auto [bx, by] = axial_dot(ib);
  const auto [cx, cy] = axial_dot(ic);
  ASSERT_GE(bx, 0.0);
  ASSERT_GE(cx, 0.0);
  EXPECT_GT(std::hypot(cx - bx, cy - by), 3.0) << "the camera's dot moves to the click";
  EXPECT_LT(std::hypot(cx - 360.0, cy - 50.0), 12.0) << "to near where the slice was clicked";
}

}  // namespace
