#include "leapcast/cost/cost.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "leapcast/hw/config.hpp"

namespace leapcast::cost {
namespace {

namespace e = hw::energy;

// Horowitz, ISSCC 2014, 45 nm: 32-bit add 0.1 pJ (linear in width), 32-bit multiply 3.1 pJ
// (proportional to the product of the operand widths). The table's compute figures must follow
// from these with the operation counts its docs state.
double add(int bits) {
  return 0.1 * bits / 32.0;
}
double mul(int a, int b) {
  return 3.1 * a * b / 1024.0;
}

TEST(EnergyTable, ComputeFiguresFollowFromTheBaseOperations) {
  const double tol = 0.01;
  EXPECT_NEAR(e::kInterpolation, 7 * (add(20) + mul(20, 10) + add(20)), tol);
  EXPECT_NEAR(e::kPosition, 3 * (mul(24, 32) + add(64)) + add(24), tol);
  EXPECT_NEAR(e::kSkipAddress, 3 * add(32) + 2 * mul(11, 22) + 2 * add(22), tol);
  EXPECT_NEAR(e::kSkipDecision, add(16) + mul(16, 17) + add(24), tol);
  EXPECT_NEAR(e::kAddress, 2 * mul(10, 20) + 2 * add(20) + 8 * add(20), tol);
  EXPECT_NEAR(e::kClassify, add(20), tol);
  EXPECT_NEAR(e::kGradient, 3 * add(20) + 3 * mul(21, 17), tol);
  EXPECT_NEAR(
      e::kShadeCosine,
      3 * mul(21, 21) + 2 * add(42) + 31 * add(42) + 16 * add(32) + 3 * mul(17, 17) + 2 * add(34),
      tol);
  EXPECT_NEAR(e::kSpecInterp, mul(17, 16) + 2 * add(17), tol);
  EXPECT_NEAR(e::kShade, 2 * mul(16, 17) + 2 * add(32) + 3 * mul(8, 17), tol);
  EXPECT_NEAR(e::kComposite, add(17) + mul(17, 12) + 3 * mul(17, 8) + 4 * add(17) + add(17), tol);
  EXPECT_NEAR(e::kPixel, 4 * add(17), tol);
  EXPECT_NEAR(e::kRaySetup, 3 * mul(32, 32) + 2 * add(64) + 31 * add(64) + 64 * add(32), tol);
}

TEST(EnergyTable, MemoryFiguresScaleThe64BitReadsByWidth) {
  // 64-bit reads: 8 KB SRAM 10 pJ, 32 KB 20 pJ, 1 MB 100 pJ, DRAM 1.3 nJ (low end).
  EXPECT_DOUBLE_EQ(e::kVoxelRead, 1300.0 * 16 / 64);
  EXPECT_DOUBLE_EQ(e::kDistanceRead, 1300.0 * 16 / 64);
  EXPECT_DOUBLE_EQ(e::kLutRead, 20.0);
  EXPECT_DOUBLE_EQ(e::kSpecRead, 10.0 * 32 / 64);
  EXPECT_DOUBLE_EQ(e::kFbWrite, 100.0 * 32 / 64);
  EXPECT_DOUBLE_EQ(e::kDmaByte, 1300.0 / 8 + 100.0 / 8);
}

TEST(FrameEnergy, SumsCountsTimesTheTableAndKeepsUploadsApart) {
  Counters c = {{"mem.voxel_reads", 1000},  {"mem.gradient_reads", 500},
                {"mem.distance_reads", 40}, {"mem.lut_reads", 300},
                {"unit.interp.ops", 300},   {"unit.skip_decide.ops", 40},
                {"unit.pixel.ops", 16},     {"dma_in_bytes", 1e6}};
  const FrameEnergy f = frame_energy(c);
  double sum = 0, voxel = -1, skip = -1;
  for (const EnergyPart& p : f.parts) {
    sum += p.pj;
    if (p.action == "voxel_read") voxel = p.pj;
    if (p.action == "skip_decision") skip = p.pj;
    EXPECT_NE(p.action, "dma_byte");
  }
  EXPECT_DOUBLE_EQ(voxel, 1500 * e::kVoxelRead);  // sample and gradient words alike
  EXPECT_DOUBLE_EQ(skip, 40 * e::kSkipDecision);
  EXPECT_DOUBLE_EQ(f.total_pj, sum);
  EXPECT_DOUBLE_EQ(f.total_pj, 1500 * e::kVoxelRead + 40 * e::kDistanceRead + 300 * e::kLutRead +
                                   300 * e::kInterpolation + 40 * e::kSkipDecision +
                                   16 * e::kPixel);
  EXPECT_DOUBLE_EQ(f.dma_pj, 1e6 * e::kDmaByte);
  EXPECT_EQ(frame_energy({}).total_pj, 0.0);
}

TEST(FrameEnergy, ACacheServesTheVoxelWordsAndDramIsPaidPerFilledByte) {
  const Counters c = {{"memory.cache", 1},
                      {"mem.voxel_reads", 1000},
                      {"mem.gradient_reads", 500},
                      {"mem.dram_bytes", 4096}};
  const FrameEnergy f = frame_energy(c);
  double voxel = -1, cached = -1, dram = -1;
  for (const EnergyPart& p : f.parts) {
    if (p.action == "voxel_read") voxel = p.pj;
    if (p.action == "cache_read") cached = p.pj;
    if (p.action == "dram_byte") dram = p.pj;
  }
  EXPECT_EQ(voxel, 0.0);
  EXPECT_DOUBLE_EQ(cached, 1500 * e::kCacheRead);
  EXPECT_DOUBLE_EQ(dram, 4096 * e::kDramByte);
  EXPECT_DOUBLE_EQ(f.total_pj, 1500 * e::kCacheRead + 4096 * e::kDramByte);
  EXPECT_DOUBLE_EQ(e::kCacheRead, 10.0 * 16 / 64);
  EXPECT_DOUBLE_EQ(e::kDramByte, 1300.0 / 8);
}

TEST(FrameTraffic, BytesFollowTheWordWidths) {
  const Traffic t = frame_traffic({{"mem.voxel_reads", 10},
                                   {"mem.gradient_reads", 6},
                                   {"mem.distance_reads", 3},
                                   {"mem.lut_reads", 2},
                                   {"mem.spec_reads", 4},
                                   {"mem.fb_writes", 5}});
  EXPECT_DOUBLE_EQ(t.voxel, 32);
  EXPECT_DOUBLE_EQ(t.distance, 6);
  EXPECT_DOUBLE_EQ(t.lut, 16);
  EXPECT_DOUBLE_EQ(t.spec, 16);
  EXPECT_DOUBLE_EQ(t.fb, 20);
  EXPECT_DOUBLE_EQ(t.total(), 90);
}

TEST(MemoryArea, SizesFromTheConfiguration) {
  MemoryConfig m;
  m.dims[0] = 256;
  m.dims[1] = 256;
  m.dims[2] = 205;
  m.pipelines = 4;
  m.rays_in_flight = 64;
  m.image_w = m.image_h = 512;
  const MemoryArea a = memory_area(m);
  ASSERT_EQ(a.items.size(), 6u);
  const auto item = [&](const std::string& n) {
    for (const MemoryItem& i : a.items)
      if (i.name == n) return i;
    ADD_FAILURE() << n;
    return MemoryItem{};
  };
  EXPECT_GE(item("voxel_banks").bytes, 256.0 * 256 * 205 * 2);  // 8 banks, each padded
  EXPECT_LE(item("voxel_banks").bytes, 258.0 * 258 * 206 * 2);
  EXPECT_DOUBLE_EQ(item("distance_banks").bytes, item("voxel_banks").bytes);
  // memory=cache adds each pipeline's brick cache to the on-chip SRAM.
  MemoryConfig with_cache = m;
  with_cache.cache_bytes = 64 * 1024;
  const MemoryArea c = memory_area(with_cache);
  ASSERT_EQ(c.items.size(), 7u);
  EXPECT_EQ(c.items.back().name, "voxel_cache");
  EXPECT_DOUBLE_EQ(c.items.back().bytes, 4.0 * 64 * 1024);
  EXPECT_NEAR(c.on_chip_mm2 - a.on_chip_mm2, 4.0 * 64 * 1024 * 8 * 0.494e-6, 1e-9);
  // Miss slots hold their rays' state in the ray slots: only the bound's 7 bits per pipeline are
  // added, however many miss slots there are.
  with_cache.cache_miss_slots = 8;
  const MemoryArea ms = memory_area(with_cache);
  ASSERT_EQ(ms.items.size(), 8u);
  EXPECT_EQ(ms.items.back().name, "cache_miss_bound");
  EXPECT_DOUBLE_EQ(hw::memory_cost::kMissCountBits, 7.0);
  EXPECT_DOUBLE_EQ(ms.items.back().bytes, 4.0 * 7 / 8);
  EXPECT_NEAR(ms.on_chip_mm2 - c.on_chip_mm2, 4.0 * 7 * 0.494e-6, 1e-12);
  with_cache.cache_miss_slots = 64;
  EXPECT_DOUBLE_EQ(memory_area(with_cache).on_chip_mm2, ms.on_chip_mm2);
  EXPECT_DOUBLE_EQ(item("lut").bytes, 4096 * 8);
  EXPECT_DOUBLE_EQ(item("spec_lut").bytes, 1025 * 4);
  EXPECT_DOUBLE_EQ(item("ray_slots").bytes, 4 * 64 * hw::memory_cost::kSlotBytes);
  EXPECT_DOUBLE_EQ(item("frame_buffer").bytes, 512 * 512 * 4);
  EXPECT_DOUBLE_EQ(item("lut").sram_mm2, 4096 * 64 * hw::memory_cost::kSramBitUm2 * 1e-6);
  EXPECT_NEAR(a.on_chip_mm2,
              item("lut").sram_mm2 + item("spec_lut").sram_mm2 + item("ray_slots").sram_mm2 +
                  item("frame_buffer").sram_mm2,
              1e-12);
  EXPECT_NEAR(a.off_chip_mb, 2 * item("voxel_banks").bytes / (1024.0 * 1024.0), 1e-9);
  m.distance = false;
  EXPECT_DOUBLE_EQ(memory_area(m).off_chip_mb, a.off_chip_mb / 2);
}

TEST(SynthResults, LoadsTheSchemaAndPricesLogic) {
  const auto r = load_synth_results(std::string(LEAPCAST_COST_FIXTURES) + "/synth_results.json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->tool, "fixture");
  EXPECT_EQ(r->node_nm, 45);
  EXPECT_DOUBLE_EQ(r->fmax_mhz, 250);
  EXPECT_DOUBLE_EQ(r->logic_mm2(4, true), 4 * 100000 * 0.8 * 1e-6);
  EXPECT_DOUBLE_EQ(r->logic_mm2(2, false), 2 * 98000 * 0.8 * 1e-6);
}

TEST(SynthResults, SharedLogicIsPricedOnceAndItsClockCounts) {
  const auto r =
      load_synth_results(std::string(LEAPCAST_COST_FIXTURES) + "/synth_results_shared.json");
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->shared_ge, 5000);
  EXPECT_DOUBLE_EQ(r->fmax_mhz, 200);
  EXPECT_DOUBLE_EQ(r->logic_mm2(4, true), (4 * 100000 + 5000) * 0.8 * 1e-6);
  EXPECT_DOUBLE_EQ(r->logic_mm2(1, false), (98000 + 5000) * 0.8 * 1e-6);
}

TEST(SynthResults, MissingFileIsNoResultAndABadOneNamesTheField) {
  EXPECT_FALSE(load_synth_results(std::string(LEAPCAST_COST_FIXTURES) + "/no_such.json"));
  try {
    load_synth_results(std::string(LEAPCAST_COST_FIXTURES) + "/bad_results.json");
    FAIL() << "no error";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("pipeline.ge"), std::string::npos) << ex.what();
  }
}

}  // namespace
}  // namespace leapcast::cost
