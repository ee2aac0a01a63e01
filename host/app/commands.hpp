// The subcommands of the leapcast CLI. main.cpp parses options (CLI11 lives only there) and calls
// these; each returns the process exit code and throws InputError for bad input.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace leapcast::app {

struct PhantomArgs {
  std::string kind;
  std::string out_dir;
  std::string size;  // "XxYxZ"
  uint64_t seed = 1;
  int threads = 0;
  bool prep = false;
};
int run_phantom(const PhantomArgs& a);

int run_info(const std::string& path);

struct PrepArgs {
  std::string volume;
  std::string out_dir;
  std::optional<int> threshold_hu;
  std::vector<int> seed_voxel;
  int threads = 0;
  bool force = false;
  bool airway = false;
};
int run_prep(const PrepArgs& a);

struct RenderArgs {
  std::string scene;
  std::string out;
  std::string backend;
  std::string method;
  std::string size;  // "WxH"
  int threads = 0;
  std::string stats;
  std::string tf;
  std::optional<double> step_mm;
  std::string shading;
  std::vector<std::string> params;
};
int run_render(const RenderArgs& a);

struct DemoArgs {
  std::string out_dir = "out";
  int threads = 0;
  bool small = false;
};
int run_demo(const DemoArgs& a);

struct BenchArgs {
  std::vector<std::string> phantoms{"pipe", "colon"};
  std::vector<std::string> sizes{"256", "512"};
  std::vector<int> threads{1, 2};
  int frames = 5;
  std::string backend = "software";
  std::string out_dir;
  bool small = false;
  bool quiet = false;
};
int run_bench(const BenchArgs& a);

struct AccuracyArgs {
  std::vector<std::string> scenes{"pipe", "colon", "chest"};
  std::string chest = "../shared/data/chest_ct_dicom";
  int size = 128;
  int frames = 3;
  int threads = 0;
  double truth_step_mm = 0.03125;
  int cycles_size = 0;  // > 0: modelled cycles from systemc at this image side
  std::string out_dir;
  bool quick = false;
  bool quiet = false;
};
int run_accuracy(const AccuracyArgs& a);

struct FlyArgs {
  std::string scene;
  std::string out_dir;
  std::string backend;
  std::string size;  // "WxH"
  std::string tf;
  std::string direction = "both";  // forward, backward or both
  int frames = 200;
  int threads = 0;
  int coverage_size = 128;  // coverage rays per frame side; 0 turns coverage off
  double clearance_mm = 1.5;
  double min_region_mm2 = 10.0;
  bool quiet = false;
};
int run_fly(const FlyArgs& a);

struct ViewArgs {
  std::string scene;
  std::string backend;
  std::string size;
  std::string script;
  std::string screenshot;  // path for --screenshot-at and the p key (default: screenshot_N.png)
  int screenshot_at = -1;
  int max_frames = -1;
  int threads = 0;
};
int run_view(const ViewArgs& a);

// "512x256" -> {512, 256}; "64x64x32" -> 3 values. Throws InputError naming `what`.
std::vector<int> parse_dims(const std::string& text, size_t count, const std::string& what);

}  // namespace leapcast::app
