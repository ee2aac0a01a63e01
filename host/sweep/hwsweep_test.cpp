#include "leapcast/hwsweep/hwsweep.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "leapcast/hw/config.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::hwsweep {
namespace {

namespace fs = std::filesystem;

// The message of the InputError `f` throws ("" if it throws none), checked to be one line.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  return "";
}

TEST(HwSweep, GridExpandsInAxisOrderLastFastest) {
  const Grid g = parse_grid({"skip_unit=on,off", "pipelines=1,2", "rays_in_flight=08,16"});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].name, "pipelines");
  EXPECT_EQ(g[1].name, "rays_in_flight");
  EXPECT_EQ(g[1].values, (std::vector<std::string>{"8", "16"}));  // canonical integers
  EXPECT_EQ(g[2].name, "skip_unit");
  const std::vector<Point> pts = expand(g);
  ASSERT_EQ(pts.size(), 8u);
  EXPECT_EQ(pts[0], (Point{{"pipelines", "1"}, {"rays_in_flight", "8"}, {"skip_unit", "on"}}));
  EXPECT_EQ(pts[1].at("skip_unit"), "off");
  EXPECT_EQ(pts[2].at("rays_in_flight"), "16");
  EXPECT_EQ(pts[7], (Point{{"pipelines", "2"}, {"rays_in_flight", "16"}, {"skip_unit", "off"}}));
}

TEST(HwSweep, BadGridSpecsGiveOneLineErrors) {
  EXPECT_NE(error_of([] { parse_grid({}); }).find("at least one axis"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"pipelines"}); }).find("NAME=V1,V2"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"lanes=1"}); }).find("unknown axis 'lanes'"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_grid({"pipelines=1", "pipelines=2"});
            }).find("given twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"pipelines=1,,2"}); }).find("empty value"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"pipelines=2,02"}); }).find("value 2 given twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"pipelines=0"}); }).find("positive integer"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"mem_latency=-3"}); }).find("positive integer"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"rays_in_flight=1.5"}); }).find("positive integer"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"banks=3"}); }).find("1, 2, 4 or 8"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"skip_unit=yes"}); }).find("on or off"), std::string::npos);
  const auto values = [](const std::string& axis, int n) {
    std::string s = axis + "=";
    for (int i = 1; i <= n; ++i) s.append(i > 1 ? "," : "").append(std::to_string(i));
    return s;
  };
  EXPECT_NE(error_of([&] {
              parse_grid({values("pipelines", 50), values("rays_in_flight", 50),
                          values("mem_latency", 50)});
            }).find("more than 100000"),
            std::string::npos);
}

TEST(HwSweep, PointArgumentsAndBackendParams) {
  const Point p = parse_point({"pipelines=4", "mem_latency=40", "skip_unit=off"});
  const auto params = backend_params(p);
  EXPECT_EQ(params.at("pipelines"), "4");
  EXPECT_EQ(params.at("voxel_mem_latency"), "40");
  EXPECT_EQ(params.at("ds_mem_latency"), "40");
  EXPECT_EQ(params.at("skip_unit"), "off");
  EXPECT_EQ(params.count("mem_latency"), 0u);
  EXPECT_NE(error_of([] {
              parse_point({"pipelines=4", "pipelines=8"});
            }).find("given twice"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_point({"--pipelines"}); }).find("NAME=VALUE"), std::string::npos);
  EXPECT_NE(error_of([] { parse_point({"banks=16"}); }).find("banks must be"), std::string::npos);
}

TEST(HwSweep, PlanWritesOneQuotedLinePerPoint) {
  PlanSettings s;
  s.program = "/opt/my build/leapcast";
  s.common_args = {"--phantom", "colon", "--prep-dir", "/tmp/it's here"};
  s.results_dir = "/r";
  const auto lines = plan_lines(parse_grid({"pipelines=1,8", "skip_unit=on,off"}), s);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0],
            "'/opt/my build/leapcast' hwsweep point --phantom colon --prep-dir '/tmp/it'\\''s "
            "here' --id 1 pipelines=1 skip_unit=on -o /r/point-00001.csv");
  EXPECT_EQ(lines[3].substr(lines[3].find(" --id")),
            " --id 4 pipelines=8 skip_unit=off -o /r/point-00004.csv");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("a;b"), "'a;b'");
}

// A switch axis takes what a backend's switch parameter takes (params.hpp's one rule), and the
// point, its command line and so its CSV carry the canonical on/off.
TEST(HwSweep, SwitchAxesTakeTheBackendsSpellings) {
  for (const char* axis :
       {"skip_unit", "cell_reuse", "gradient_block", "ray_wave_sync", "cache_prefetch"}) {
    const std::string name = axis;
    const Grid g = parse_grid({name + "=1,false"});
    ASSERT_EQ(g.size(), 1u);
    EXPECT_EQ(g[0].values, (std::vector<std::string>{"on", "off"})) << name;
    EXPECT_EQ(parse_point({name + "=true"}).at(name), "on");
    EXPECT_EQ(parse_point({name + "=0"}).at(name), "off");
    EXPECT_EQ(backend_params(parse_point({name + "=1"})).at(name), "on");
    EXPECT_EQ(error_of([&] { parse_grid({name + "=on,1"}); }),
              "--grid '" + name + "=on,1': value on given twice");
    EXPECT_EQ(
        error_of([&] { parse_point({name + "=yes"}); }),
        "point '" + name + "=yes': " + name + " must be on or off (or 1/0, true/false), got 'yes'");
  }
  PlanSettings s;
  s.program = "leapcast";
  s.results_dir = "/r";
  EXPECT_EQ(plan_lines(parse_grid({"skip_unit=true"}), s)[0],
            "leapcast hwsweep point --id 1 skip_unit=on -o /r/point-00001.csv");
}

FrameStats frame(double cycles, double pipes) {
  FrameStats f;
  f.backend = "systemc";
  f.method = "leap";
  f.leap_status = "valid";
  f.rays = 100;
  f.samples = 250;
  f.leaps = 50;
  f.iterations = 300;
  f.counters["cycles"] = cycles;
  f.counters["pipelines"] = pipes;
  f.counters["rays_in_flight"] = 16;
  f.counters["clock_mhz"] = 200;
  f.counters["unit.skip.busy"] = 0.5 * cycles * pipes;
  f.counters["banks"] = 8;
  f.counters["mem_ports"] = 1;
  f.counters["voxel_mem_latency"] = 20;
  f.counters["ds_mem_latency"] = 20;
  f.counters["lut_latency"] = 1;
  f.counters["skip_unit"] = 1;
  f.counters["cell_reuse"] = 1;
  f.counters["gradient_block"] = 0;
  f.counters["lat.shade_cosine_cycles"] = 50;
  // The shared port served 2 words per cycle of its 8 read slots; the pipelines' own busy
  // counters overlap (several are served in one cycle) and are not its share.
  f.counters["unit.vox_mem.busy"] = 0.6 * cycles * pipes;
  f.counters["mem.voxel_reads"] = 1.5 * cycles;
  f.counters["mem.gradient_reads"] = 0.5 * cycles;
  f.counters["unit.skip.ops"] = 0.5 * cycles * pipes;
  f.counters["energy.total_uj"] = 40;
  f.counters["energy.voxel_read_uj"] = 30;
  f.counters["energy.dma_uj"] = 1000;
  f.counters["bytes.total"] = 5000;
  f.counters["bytes.voxel"] = 4 * cycles;
  f.counters["unit.newstage.busy"] = 0.1 * cycles * pipes;
  f.counters["mem.bank_conflict_cycles"] = 0.125 * cycles * pipes;
  f.counters["sched.ray_slot_idle"] = 0.0;
  f.counters["sim.wall_s"] = 1.5;
  return f;
}

TEST(HwSweep, SummaryReportsCyclesFpsAndUtilisation) {
  PointInfo info;
  info.id = 7;
  info.phantom = "colon-small";
  info.size = 128;
  info.views = {"colon_a", "colon_b"};
  info.point = parse_point({"pipelines=2", "banks=4"});
  const Table t = summarise(info, {frame(1e6, 2), frame(3e6, 2)});
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.at(0, "id"), "7");
  EXPECT_EQ(t.at(0, "views"), "colon_a+colon_b");
  EXPECT_EQ(t.at(0, "banks"), "4");
  EXPECT_EQ(t.at(0, "mem_latency"), "20");  // not given: the value the backend used
  EXPECT_EQ(t.at(0, "gradient_block"), "off");
  EXPECT_EQ(t.at(0, "shade_cosine_cycles"), "50");
  EXPECT_EQ(t.at(0, "clock_mhz"), "200");
  EXPECT_EQ(t.at(0, "rays_in_flight"), "16");  // from the counters
  EXPECT_DOUBLE_EQ(t.number(0, "cycles_per_frame"), 2e6);
  EXPECT_DOUBLE_EQ(t.number(0, "fps_modelled"), 100.0);
  EXPECT_DOUBLE_EQ(t.number(0, "frame_ms"), 10.0);
  EXPECT_DOUBLE_EQ(t.number(0, "util.skip"), 0.5);
  EXPECT_DOUBLE_EQ(t.number(0, "util.vox_mem"), 0.25);
  EXPECT_DOUBLE_EQ(t.number(0, "util.pixel"), 0.0);
  EXPECT_DOUBLE_EQ(t.number(0, "util.newstage"), 0.1);  // an unknown stage still gets a column
  EXPECT_DOUBLE_EQ(t.number(0, "bank_wait_frac"), 0.125);
  EXPECT_DOUBLE_EQ(t.number(0, "samples_per_ray"), 2.5);
  EXPECT_DOUBLE_EQ(t.number(0, "sim_wall_s"), 3.0);
  EXPECT_EQ(t.at(0, "busiest_unit"), "skip");
  EXPECT_EQ(t.at(0, "stall_reason"), "latency");  // nothing near saturation
  EXPECT_DOUBLE_EQ(t.number(0, "energy_per_frame_uj"), 40.0);
  EXPECT_DOUBLE_EQ(t.number(0, "frames_per_joule"), 25000.0);
  EXPECT_DOUBLE_EQ(t.number(0, "energy.voxel_read_uj"), 30.0);
  EXPECT_EQ(t.column("energy.dma_uj"), -1);                 // uploads are not the frame's
  EXPECT_DOUBLE_EQ(t.number(0, "bytes_per_sample"), 20.0);  // 2 x 5000 bytes, 2 x 250 samples
  EXPECT_DOUBLE_EQ(t.number(0, "vox_port_peak_gbs"), 3.2);  // 8 slots x 2 B x 200 MHz
  EXPECT_EQ(t.at(0, "area_mm2"), "unknown");                // no synthesis results
  EXPECT_EQ(t.at(0, "clock_reachable"), "unknown");
  EXPECT_GT(t.number(0, "memory_mm2"), 0.0);
  EXPECT_NE(error_of([&] { summarise(info, {FrameStats{}}); }).find("no cycle counters"),
            std::string::npos);
  EXPECT_NE(error_of([&] { summarise(info, {}); }).find("no frames"), std::string::npos);
}

TEST(HwSweep, ASaturatedSharedPortIsTheBottleneck) {
  PointInfo info;
  info.id = 1;
  info.size = 64;
  info.point = parse_point({"pipelines=4"});
  FrameStats f = frame(1e6, 4);
  // Four pipelines each served in 42 % of the cycles: 1.68 in sum, which is no share. The port's
  // read slots were 98 % used.
  f.counters["unit.vox_mem.busy"] = 0.42 * 1e6 * 4;
  f.counters["mem.voxel_reads"] = 0.98 * 8 * 1e6;
  f.counters["mem.gradient_reads"] = 0;
  f.counters["unit.address.busy"] = 0.76 * 1e6 * 4;
  f.counters["unit.address.ops"] = 0.76 * 1e6 * 4;
  cost::SynthResults synth;
  synth.ge_area_um2 = 1.0;
  synth.pipeline_ge = 1e5;
  synth.skip_unit_ge = 4e3;
  synth.fmax_mhz = 150;
  info.synth = synth;
  const Table t = summarise(info, {f});
  EXPECT_EQ(t.at(0, "busiest_unit"), "vox_mem");
  EXPECT_DOUBLE_EQ(t.number(0, "util.vox_mem"), 0.98);
  EXPECT_EQ(t.at(0, "stall_reason"), "memory port vox_mem");
  EXPECT_DOUBLE_EQ(t.number(0, "logic_mm2"), 0.4);
  EXPECT_NEAR(t.number(0, "area_mm2"), 0.4 + t.number(0, "memory_mm2"), 1e-4);
  EXPECT_EQ(t.at(0, "clock_reachable"), "no");  // 200 MHz modelled, 150 reachable
  EXPECT_DOUBLE_EQ(t.number(0, "fmax_mhz"), 150.0);
  // The issue roof: 4 pipelines x 200 MHz x 250 samples / 3.04e6 address operations.
  EXPECT_NEAR(t.number(0, "issue_roof_samples_per_s"), 4 * 200e6 * 250 / 3.04e6, 1.0);
  info.point = parse_point({"pipelines=4", "skip_unit=off"});
  EXPECT_NEAR(summarise(info, {f}).number(0, "logic_mm2"), 0.4 - 4 * 0.004, 1e-4);
  // Rows measured without results are priced the same way at merge time.
  info.synth.reset();
  info.point = parse_point({"pipelines=4"});
  Table later = summarise(info, {f});
  EXPECT_EQ(later.at(0, "area_mm2"), "unknown");
  price_logic(later, synth);
  EXPECT_EQ(later.rows, t.rows);
}

TEST(HwSweep, EveryKnobIsAnAxis) {
  const Grid g =
      parse_grid({"clock_mhz=100,200", "lut_latency=1,4", "cell_reuse=on,off", "gradient_block=off",
                  "shade_cosine_cycles=20,50", "voxel_mem_latency=10", "ds_mem_latency=40"});
  EXPECT_EQ(expand(g).size(), 16u);
  const auto params = backend_params(expand(g)[0]);
  EXPECT_EQ(params.at("shade_cosine_cycles"), "20");
  EXPECT_EQ(params.at("cell_reuse"), "on");
  EXPECT_EQ(params.at("clock_mhz"), "100");
  EXPECT_NE(error_of([] {
              parse_grid({"mem_latency=10", "voxel_mem_latency=20"});
            }).find("mem_latency sets voxel_mem_latency"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_point({"mem_latency=10", "ds_mem_latency=20"});
            }).find("give one of them"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"cell_reuse=yes"}); }).find("on or off"), std::string::npos);
}

TEST(HwSweep, TheMemorySystemAndTheRayOrderAreAxes) {
  const Grid g = parse_grid({"memory=banks,cache", "ray_tile=0,8"});
  const auto points = expand(g);
  ASSERT_EQ(points.size(), 4u);
  const auto params = backend_params(points.back());
  EXPECT_EQ(params.at("memory"), "cache");
  EXPECT_EQ(params.at("ray_tile"), "8");
  EXPECT_NE(error_of([] { parse_grid({"memory=sram"}); }).find("banks or cache"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"ray_tile=-1"}); }).find("positive integer"),
            std::string::npos);
  // Not given, the columns hold what the backend used.
  PointInfo info;
  info.id = 1;
  info.phantom = "colon";
  info.size = 16;
  info.views = {"colon_b"};
  FrameStats f = frame(1e6, 1);
  f.counters["memory.cache"] = 1;
  f.counters["ray_tile"] = 8;
  const Table t = summarise(info, {f});
  EXPECT_EQ(t.at(0, "memory"), "cache");
  EXPECT_EQ(t.at(0, "ray_tile"), "8");
}

TEST(HwSweep, TheCacheAndDramKnobsAreAxes) {
  const Grid g =
      parse_grid({"memory=cache", "ray_tile=16", "ray_tile_rows=0,8", "dram_brick_order=0,1",
                  "cache_prefetch=on,off", "cache_prefetch_bricks=0,2", "ray_wave_sync=off"});
  const auto points = expand(g);
  ASSERT_EQ(points.size(), 16u);
  const auto params = backend_params(points.back());
  EXPECT_EQ(params.at("ray_tile_rows"), "8");
  EXPECT_EQ(params.at("dram_brick_order"), "1");
  EXPECT_EQ(params.at("cache_prefetch"), "off");
  EXPECT_EQ(params.at("cache_prefetch_bricks"), "2");
  EXPECT_NE(error_of([] { parse_grid({"dram_brick_order=2"}); }).find("Morton"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid({"ray_wave_sync=2"}); }).find("on or off"), std::string::npos);
  EXPECT_EQ(
      backend_params(expand(parse_grid({"cache_miss_slots=0,8"})).back()).at("cache_miss_slots"),
      "8");
  EXPECT_NE(error_of([] { parse_grid({"cache_miss_slots=65"}); }).find("[0, 64]"),
            std::string::npos);
  // A swept knob's column holds the point's value; one not swept, the default the backend used.
  PointInfo info;
  info.id = 1;
  info.phantom = "colon";
  info.size = 16;
  info.views = {"colon_b"};
  info.point = {{"dram_brick_order", "1"}};
  FrameStats f = frame(1e6, 1);
  f.counters["cache_bricks"] = 512;
  const Table t = summarise(info, {f});
  EXPECT_EQ(t.at(0, "dram_brick_order"), "1");
  EXPECT_EQ(t.at(0, "ray_tile_rows"), std::to_string(hw::kRayTileRows));
  EXPECT_EQ(t.at(0, "cache_bricks"), "512");
}

class MergeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hwsweep_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string point_csv(int id, double cycles) {
    PointInfo info;
    info.id = id;
    info.phantom = "colon-small";
    info.size = 64;
    info.views = {"colon_b"};
    info.point = parse_point({"pipelines=2"});
    return to_csv(summarise(info, {frame(cycles, 2)}));
  }
  fs::path dir_;
};

TEST_F(MergeTest, GathersPointsSortedByIdAndRoundTrips) {
  write("point-00002.csv", point_csv(2, 4e6));
  write("point-00001.csv", point_csv(1, 2e6));
  write(".point-00003.csv.tmp-123-4", "half a fi");  // an unfinished atomic write
  write("notes.txt", "ignored");
  const Table t = merge_dir(dir_.string(), 2);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.at(0, "id"), "1");
  EXPECT_DOUBLE_EQ(t.number(1, "fps_modelled"), 50.0);
  const Table back = parse_csv(to_csv(t), "merged");
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.rows, t.rows);
  const std::string md = to_markdown(t);
  EXPECT_NE(md.find("| 2 | 2 | 16 | 20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("skip (50 %)"), std::string::npos) << md;
}

TEST_F(MergeTest, BadInputGivesOneLineErrors) {
  EXPECT_NE(error_of([&] { merge_dir((dir_ / "nope").string()); }).find("not a folder"),
            std::string::npos);
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("no point-*.csv"), std::string::npos);
  write("point-00001.csv", point_csv(1, 2e6));
  EXPECT_NE(error_of([&] { merge_dir(dir_.string(), 3); }).find("2 of 3 points missing (2,3)"),
            std::string::npos);
  write("point-00009.csv", point_csv(1, 2e6));
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("point 1 appears twice"),
            std::string::npos);
  fs::remove(dir_ / "point-00001.csv");
  write("point-00009.csv", "id,pipelines\n9,2\n");
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("no column"), std::string::npos);
  write("point-00009.csv", "");
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("empty file"), std::string::npos);
  std::string bad = point_csv(9, 2e6);
  bad.resize(bad.rfind(','));  // a truncated row
  write("point-00009.csv", bad);
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("point-00009.csv:2: "),
            std::string::npos);
  write("point-00009.csv", point_csv(9, 2e6));
  write("point-00010.csv", "id,other\n10,1\n");
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("header differs"), std::string::npos);
  std::string nan = point_csv(10, 2e6);
  ASSERT_NE(nan.find(",2000000.0,"), std::string::npos);
  nan.replace(nan.find(",2000000.0,"), 11, ",abc,");
  write("point-00010.csv", nan);
  EXPECT_NE(error_of([&] { merge_dir(dir_.string()); }).find("cycles_per_frame 'abc'"),
            std::string::npos);
  write("point-00010.csv", point_csv(10, 2e6));
  EXPECT_NE(error_of([&] { merge_dir(dir_.string(), 9); }).find("8 of 9 points missing"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { merge_dir(dir_.string()); }), "");
}

}  // namespace
}  // namespace leapcast::hwsweep
