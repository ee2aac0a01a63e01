// The SystemC model against dp::trace_ray, and its registers, banks, counters and effect gating.
// SystemC elaborates once per process: every TEST uses the one SimTop of its process (CTest runs
// each TEST in its own process).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "leapcast/hw/config.hpp"
#include "leapcast/sc/pipeline.hpp"
#include "leapcast/sc/sim_top.hpp"
#include "leapcast/sc/voxel_cache.hpp"
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
#include "leapcast/rtl/units.hpp"
#endif
#include "synthetic_scene.hpp"

namespace leapcast::sc::test {
namespace {

namespace r = hw::reg;
using dp::GradMode;
using dp::LeapMode;
using dp::ShadeMode;

std::unique_ptr<SimTop>& sim_slot() {
  static std::unique_ptr<SimTop> sim;
  return sim;
}
SimTop& sim() {
  auto& s = sim_slot();
  if (!s) s = std::make_unique<SimTop>(SimConfig{});
  return *s;
}

struct Loaded {
  SyntheticScene scene{16};
  MemoryMap map;
};
Loaded& loaded() {
  static Loaded l = [] {
    Loaded x;
    x.map = load_scene(sim(), x.scene);
    return x;
  }();
  return l;
}

void expect_matches_reference(const dp::FrameRegs& regs, const std::string& what) {
  Loaded& l = loaded();
  const FrameOut out = run_frame(sim(), l.map, regs);
  const Reference ref = reference_frame(l.scene, regs);
  ASSERT_EQ(out.status & r::STATUS_ERROR_MASK, 0u) << what << ": " << sim().device().last_error();
  EXPECT_EQ(out.rgba, ref.rgba) << what;
  EXPECT_EQ(out.counters.iterations, ref.iterations) << what;
  EXPECT_EQ(out.counters.samples, ref.samples) << what;
  EXPECT_EQ(out.counters.shaded, ref.shaded) << what;
  EXPECT_EQ(out.counters.leaps, ref.leaps) << what;
  EXPECT_EQ(out.counters.terminated, ref.terminated) << what;
  EXPECT_EQ(out.counters.rays_hit, ref.hit) << what;
  EXPECT_EQ(out.counters.rays, uint64_t(regs.img_w) * regs.img_h) << what;
  // The readback through the register map agrees with the model's own record.
  const uint64_t samples =
      uint64_t(sim().read_reg(r::CNT_SAMPLES_HI)) << 32 | sim().read_reg(r::CNT_SAMPLES_LO);
  EXPECT_EQ(samples, ref.samples) << what;
}

TEST(ScModel, RegisterFileFollowsTheGeneratedMap) {
  SimTop& s = sim();
  EXPECT_EQ(s.read_reg(r::ID), r::ID_RESET);
  EXPECT_EQ(s.read_reg(r::VERSION), r::VERSION_RESET);
  const uint32_t cfg = s.read_reg(r::HW_CONFIG);
  EXPECT_EQ((cfg & r::HW_CONFIG_PIPELINES_MASK) >> r::HW_CONFIG_PIPELINES_SHIFT,
            uint32_t(hw::kPipelines));
  EXPECT_EQ((cfg & r::HW_CONFIG_BANKS_MASK) >> r::HW_CONFIG_BANKS_SHIFT, 8u);
  EXPECT_THROW(s.write_reg(r::ID, 1), std::runtime_error);  // read-only
  EXPECT_THROW(s.write_reg(0x0FC, 1), std::runtime_error);  // not in the map
  EXPECT_THROW(s.read_reg(0x0FC), std::runtime_error);
  s.write_reg(r::MARGIN, 0x1234);
  EXPECT_EQ(s.read_reg(r::MARGIN), 0x1234u);
  s.write_reg(r::CTRL, r::CTRL_IRQ_EN_MASK);
  EXPECT_EQ(s.read_reg(r::CTRL), r::CTRL_IRQ_EN_MASK);
  EXPECT_EQ(s.read_reg(kCounterCount), uint32_t(counter_names().size()));
}

TEST(ScModel, EveryEffectCombinationMatchesTraceRay) {
  const SyntheticScene& s = loaded().scene;
  int combos = 0;
  for (LeapMode leap : {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper}) {
    for (ShadeMode shade : {ShadeMode::kNone, ShadeMode::kDiffuse, ShadeMode::kPhong}) {
      for (GradMode grad : {GradMode::kCentral, GradMode::kCell}) {
        if (shade == ShadeMode::kNone && grad == GradMode::kCell) continue;
        for (bool ert : {false, true}) {
          const dp::FrameRegs g =
              synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 20, 0.3, {shade, grad, leap, ert});
          std::ostringstream what;
          what << "leap " << int(leap) << " shade " << int(shade) << " grad " << int(grad)
               << " ert " << ert;
          expect_matches_reference(g, what.str());
          ++combos;
        }
      }
    }
  }
  EXPECT_EQ(combos, 30);
}

TEST(ScModel, TimingKnobsChangeCyclesButNeverPixels) {
  const SyntheticScene& s = loaded().scene;
  const dp::FrameRegs g =
      synthetic_frame(s, {5.3, 6.1, -2.0}, 32, 32, 0.25,
                      {ShadeMode::kPhong, GradMode::kCentral, LeapMode::kLossless, true});
  const Reference ref = reference_frame(s, g);
  uint64_t few_rays = 0, many_rays = 0;
  for (int pipes : {1, 3, 8}) {
    for (int rays : {1, 4, 32}) {
      for (int banks : {2, 8}) {
        SimConfig c;
        c.pipelines = pipes;
        c.rays_in_flight = rays;
        c.banks = banks;
        c.voxel_mem_latency = 30;
        c.quantum = 97;
        sim().device().configure(c);
        const FrameOut out = run_frame(sim(), loaded().map, g);
        EXPECT_EQ(out.rgba, ref.rgba) << pipes << " " << rays << " " << banks;
        EXPECT_EQ(out.counters.samples, ref.samples);
        EXPECT_EQ(out.counters.leaps, ref.leaps);
        if (pipes == 1 && banks == 8 && rays == 1) few_rays = out.counters.cycles;
        if (pipes == 1 && banks == 8 && rays == 32) many_rays = out.counters.cycles;
        if (banks == 8 && pipes == 1) {
          EXPECT_EQ(out.counters.bank_conflict_cycles, 0u);
        }
        if (banks == 2) {
          EXPECT_GT(out.counters.bank_conflict_cycles, 0u);
        }
      }
    }
  }
  // Rays in flight hide the memory latency.
  EXPECT_LT(many_rays * 4, few_rays);
}

TEST(ScModel, DisabledEffectsAreNotBuiltAndCostNoEvents) {
  const SyntheticScene& s = loaded().scene;
  SimConfig c;
  c.quantum = 16;
  sim().device().configure(c);
  auto frame = [&](dp::FrameFlags flags, uint64_t* deltas) {
    const dp::FrameRegs g = synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 24, 0.25, flags);
    const uint64_t d0 = sc_core::sc_delta_count();
    const FrameOut out = run_frame(sim(), loaded().map, g);
    *deltas = sc_core::sc_delta_count() - d0;
    return out.counters;
  };
  uint64_t d_full = 0, d_plain = 0;
  const FrameCounters full =
      frame({ShadeMode::kPhong, GradMode::kCentral, LeapMode::kLossless, true}, &d_full);
  const FrameCounters plain =
      frame({ShadeMode::kNone, GradMode::kCentral, LeapMode::kPure, true}, &d_plain);
  auto st = [](const FrameCounters& f, Stage s) { return f.stage[int(s)]; };
  for (Stage unused : {Stage::kSkip, Stage::kDsMem, Stage::kGradient, Stage::kShadeCos,
                       Stage::kSpecLut, Stage::kShade}) {
    EXPECT_GT(st(full, unused).built, 0u) << stage_name(unused);
    EXPECT_GT(st(full, unused).ops, 0u) << stage_name(unused);
    EXPECT_EQ(st(plain, unused).built, 0u) << stage_name(unused);
    EXPECT_EQ(st(plain, unused).busy, 0u) << stage_name(unused);
    EXPECT_EQ(st(plain, unused).ops, 0u) << stage_name(unused);
  }
  EXPECT_EQ(plain.gradient_reads, 0u);
  EXPECT_EQ(plain.distance_reads, 0u);
  EXPECT_EQ(plain.spec_reads, 0u);
  EXPECT_GT(full.gradient_reads, 0u);
  EXPECT_GT(full.distance_reads, 0u);
  EXPECT_GT(full.spec_reads, 0u);
  // Fewer units: fewer datapath calls, fewer cycles, fewer SystemC wake-ups and delta cycles.
  EXPECT_LT(plain.unit_calls, full.unit_calls);
  EXPECT_LT(plain.cycles, full.cycles);
  EXPECT_LT(plain.activations, full.activations);
  EXPECT_LT(d_plain, d_full);
}

TEST(ScModel, LeapFramesAreRejectedWithoutASkipUnit) {
  const SyntheticScene& s = loaded().scene;
  SimConfig c;
  c.skip_unit = false;
  sim().device().configure(c);
  const dp::FrameRegs leap =
      synthetic_frame(s, {5.3, 6.1, -2.0}, 8, 8, 0.25,
                      {ShadeMode::kNone, GradMode::kCentral, LeapMode::kLossless, true});
  const FrameOut bad = run_frame(sim(), loaded().map, leap);
  EXPECT_NE(bad.status & r::STATUS_ERROR_MASK, 0u);
  EXPECT_NE(bad.status & r::STATUS_DONE_MASK, 0u);
  dp::FrameRegs pure = leap;
  pure.flags.leap = LeapMode::kPure;
  const FrameOut ok = run_frame(sim(), loaded().map, pure);
  EXPECT_EQ(ok.status & r::STATUS_ERROR_MASK, 0u);
  EXPECT_EQ(ok.rgba, reference_frame(s, pure).rgba);
  // The simulator is shared by every test in this process: give the next one the default device.
  sim().device().configure(SimConfig{});
}

TEST(ScModel, SkipUnitCutsCycles) {
  const SyntheticScene& s = loaded().scene;
  dp::FrameRegs g = synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 24, 0.1,
                                    {ShadeMode::kPhong, GradMode::kCentral, LeapMode::kPure, true});
  const FrameOut pure = run_frame(sim(), loaded().map, g);
  g.flags.leap = LeapMode::kLossless;
  const FrameOut leap = run_frame(sim(), loaded().map, g);
  EXPECT_EQ(pure.rgba, leap.rgba);
  EXPECT_LT(leap.counters.cycles, pure.counters.cycles);
  EXPECT_LT(leap.counters.samples, pure.counters.samples);
}

// ray_end_early moves the loop test into the operations that advance the index: the position
// stage then issues once per loop trip (without it once more per ray that was set up), and
// nothing the frame computes changes.
TEST(ScModel, RayEndEarlySavesThePositionTripThatEndsARay) {
  const SyntheticScene& s = loaded().scene;
  for (const LeapMode leap : {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper}) {
    const dp::FrameRegs g = synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 24, 0.25,
                                            {ShadeMode::kPhong, GradMode::kCentral, leap, false});
    FrameCounters cnt[2];
    for (int early : {0, 1}) {
      SimConfig c;
      c.ray_end_early = early;
      sim().device().configure(c);
      const FrameOut out = run_frame(sim(), loaded().map, g);
      ASSERT_EQ(out.status & r::STATUS_ERROR_MASK, 0u);
      EXPECT_EQ(out.rgba, reference_frame(s, g).rgba) << int(leap) << " " << early;
      cnt[early] = out.counters;
    }
    const uint64_t trips = cnt[0].iterations;
    EXPECT_EQ(cnt[1].iterations, trips);
    EXPECT_EQ(cnt[1].samples, cnt[0].samples);
    EXPECT_EQ(cnt[1].stage[int(Stage::kPosition)].ops, trips) << int(leap);
    EXPECT_GT(cnt[0].stage[int(Stage::kPosition)].ops, trips) << int(leap);
    EXPECT_LE(cnt[0].stage[int(Stage::kPosition)].ops, trips + cnt[0].rays) << int(leap);
    // Not longer on this scene in any mode; shorter when a last ray's ending trip was late.
    EXPECT_LE(cnt[1].cycles, cnt[0].cycles) << int(leap);
  }
  sim().device().configure(SimConfig{});
}

// cache_miss_slots: a lookup that misses parks its ray in a miss slot instead of leaving the
// voxel stage for a second turn after its fill. The frame computes the same thing; the voxel
// stage spends a turn only on each access (busy = ops + second turns). A step of one voxel
// makes nearly every sample an access, so the voxel stage is the busy one and the frame is
// shorter with the slots (3 446, 3 372 and 3 296 cycles for 0, 2 and 64 slots).
TEST(ScModel, CacheMissSlotsSpareTheVoxelStageTheSecondTurn) {
  const SyntheticScene& s = loaded().scene;
  const dp::FrameRegs g =
      synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 24, 1.0,
                      {ShadeMode::kPhong, GradMode::kCentral, LeapMode::kPure, false});
  const Reference ref = reference_frame(s, g);
  const int slots[] = {0, 2, 64};
  FrameCounters cnt[3];
  for (int i = 0; i < 3; ++i) {
    SimConfig c;
    c.memory = SimConfig::Memory::kCache;
    c.ray_tile = 4;
    c.cache_prefetch = false;  // more misses
    c.ray_end_early = 1;
    c.cache_miss_slots = slots[i];
    sim().device().configure(c);
    const FrameOut out = run_frame(sim(), loaded().map, g);
    ASSERT_EQ(out.status & r::STATUS_ERROR_MASK, 0u) << sim().device().last_error();
    EXPECT_EQ(out.rgba, ref.rgba) << slots[i];
    EXPECT_EQ(out.counters.samples, ref.samples) << slots[i];
    EXPECT_EQ(out.counters.shaded, ref.shaded) << slots[i];
    cnt[i] = out.counters;
    const StageCounters& vox = cnt[i].stage[int(Stage::kVoxMem)];
    EXPECT_EQ(vox.busy, vox.ops + cnt[i].cache_replays) << slots[i];
    EXPECT_EQ(cnt[i].cache_miss_parks + cnt[i].cache_replays, cnt[i].cache_access_misses)
        << slots[i];
    EXPECT_EQ(vox.ops, cnt[0].stage[int(Stage::kVoxMem)].ops) << slots[i];
    EXPECT_EQ(cnt[i].iterations, cnt[0].iterations) << slots[i];
  }
  EXPECT_GT(cnt[0].cache_access_misses, 0u);
  EXPECT_EQ(cnt[0].cache_miss_parks, 0u);
  // Two slots: some misses park, some find both taken and take their second turn.
  EXPECT_GT(cnt[1].cache_miss_parks, 0u);
  EXPECT_GT(cnt[1].cache_replays, 0u);
  EXPECT_LT(cnt[1].cache_replays, cnt[0].cache_replays);
  // As many slots as rays: no miss ever takes a second turn.
  EXPECT_EQ(cnt[2].cache_replays, 0u);
  EXPECT_LE(cnt[1].cycles, cnt[0].cycles);
  EXPECT_LE(cnt[2].cycles, cnt[1].cycles);
  sim().device().configure(SimConfig{});
}

// The model times each stage with the LATENCY localparams the Verilated units were built with
// (both come from the latencies section of leapcast_hw.json; this checks the RTL really has them).
TEST(ScModel, StageLatenciesAreTheRtlUnitLatencies) {
#ifndef LEAPCAST_HAVE_RTL_BRIDGE
  GTEST_SKIP() << "this build has no Verilated units";
#else
  SimConfig c;
  c.lut_latency = 3;
  const std::array<int, kStageCount> l = stage_latencies(c);
  EXPECT_EQ(l[int(Stage::kSkip)], rtl::RtlSkipAddress().latency());
  EXPECT_EQ(l[int(Stage::kSkipDecide)], rtl::RtlSkip().latency());
  EXPECT_EQ(l[int(Stage::kAddress)], rtl::RtlSampleAddress().latency());
  EXPECT_EQ(l[int(Stage::kInterp)], rtl::RtlTrilinear().latency());
  EXPECT_EQ(l[int(Stage::kClassify)],
            rtl::RtlLutIndex().latency() + c.lut_latency + rtl::RtlClassify().latency());
  EXPECT_EQ(l[int(Stage::kGradient)], rtl::RtlGradientCentral().latency());
  EXPECT_EQ(l[int(Stage::kGradient)], rtl::RtlGradientCell().latency());
  EXPECT_EQ(l[int(Stage::kShadeCos)], rtl::RtlShadeCosine().latency());
  EXPECT_EQ(l[int(Stage::kShade)], rtl::RtlShade().latency());
  EXPECT_EQ(l[int(Stage::kComposite)], rtl::RtlComposite().latency());
  EXPECT_EQ(l[int(Stage::kPixel)], rtl::RtlPixel().latency());
  EXPECT_EQ(l[int(Stage::kSpecLut)], c.lut_latency);
  EXPECT_EQ(l[int(Stage::kVoxMem)], c.voxel_mem_latency);
  EXPECT_EQ(l[int(Stage::kDsMem)], c.ds_mem_latency);
#endif
}

// A gradient_block fetch reads each voxel of the six neighbour cells once, less the sample
// cell's: 24 words, 3 per bank, inside the volume; fewer where cells leave the volume.
TEST(ScModel, GradientBlockReadsTheNeighbourhoodOnce) {
  const dp::Vec3i32 dims{10, 9, 7};
  auto count = [&](dp::Vec3i32 base) {
    dp::Vec3i32 pos;
    for (int a = 0; a < 3; ++a) pos[a] = base[a] * (1 << hw::kPosFracBits) + 1234;
    const dp::AddressOut cell = dp::sample_address({pos, dims}, {});
    std::array<dp::AddressOut, 6> nb;
    for (int n = 0; n < 6; ++n) {
      nb[size_t(n)] =
          dp::sample_address({dp::neighbour_position(pos, n / 2, n % 2 ? -1 : 1, {}), dims}, {});
    }
    return gradient_block_words(cell, nb);
  };
  const std::array<uint8_t, 8> inside = count({4, 3, 2});
  for (uint8_t w : inside) EXPECT_EQ(w, 3);
  int corner_total = 0;
  for (uint8_t w : count({-1, -1, -1})) corner_total += w;
  // Cell (-1,-1,-1) holds one voxel of the volume; its neighbours add (1,0,0), (0,1,0), (0,0,1).
  EXPECT_EQ(corner_total, 3);
}

TEST(ScModel, CellReuseAndGradientBlockSaveReadsButNeverChangePixels) {
  const SyntheticScene& s = loaded().scene;
  const dp::FrameRegs g =
      synthetic_frame(s, {5.3, 6.1, -2.0}, 24, 24, 0.1,
                      {ShadeMode::kPhong, GradMode::kCentral, LeapMode::kLossless, true});
  const Reference ref = reference_frame(s, g);
  FrameCounters plain, both;
  for (bool on : {false, true}) {
    SimConfig c;
    c.cell_reuse = on;
    c.gradient_block = on;
    sim().device().configure(c);
    const FrameOut out = run_frame(sim(), loaded().map, g);
    EXPECT_EQ(out.rgba, ref.rgba) << on;
    EXPECT_EQ(out.counters.samples, ref.samples) << on;
    EXPECT_EQ(out.counters.leaps, ref.leaps) << on;
    (on ? both : plain) = out.counters;
  }
  EXPECT_EQ(plain.cell_reuses, 0u);
  EXPECT_EQ(plain.block_reuses, 0u);
  EXPECT_GT(both.cell_reuses, 0u);
  EXPECT_GT(both.block_reuses, 0u);
  EXPECT_LT(both.voxel_reads, plain.voxel_reads);
  EXPECT_LT(both.gradient_reads, plain.gradient_reads);
  EXPECT_LT(both.cycles, plain.cycles);
}

// A 2x2x2 block of bricks: linear order puts it in four rows of two banks (x runs of 16 bricks
// per row), Morton order in one row.
TEST(ScModel, MortonBrickOrderKeepsABrickBlockInOneDramRow) {
  for (const int order : {0, 1}) {
    SimConfig sim;
    sim.memory = SimConfig::Memory::kCache;
    sim.dram_brick_order = order;
    FrameCounters cnt;
    Dram dram(sim);
    VoxelCache cache(sim, {64, 64, 64});
    const uint64_t ready = cache.access({0, 0, 0}, {7, 7, 7}, 0, dram, cnt);
    EXPECT_EQ(cnt.cache_brick_misses, 8u);
    EXPECT_EQ(cnt.dram_row_misses, order == 0 ? 4u : 1u) << "order " << order;
    EXPECT_EQ(cnt.dram_row_hits, order == 0 ? 4u : 7u) << "order " << order;
    EXPECT_EQ(cnt.dram_bus_cycles, 8u * 128u / uint64_t(sim.dram_bytes_per_cycle));
    EXPECT_GT(ready, 0u);
    EXPECT_EQ(cnt.cache_access_misses, 1u);
    // Every brick now waits in flight: the same box again misses no brick but waits.
    cache.access({0, 0, 0}, {7, 7, 7}, 1, dram, cnt);
    EXPECT_EQ(cnt.cache_inflight_waits, 1u);
    EXPECT_EQ(cnt.cache_brick_misses, 8u);
  }
}

// A one-set cache of 8 bricks swept by 9 bricks: the ninth evicts the first, which is then
// fetched again (a refetch, not a compulsory miss).
TEST(ScModel, CacheCountsEvictionsAndRefetches) {
  SimConfig sim;
  sim.memory = SimConfig::Memory::kCache;
  sim.cache_bricks = 8;
  sim.cache_ways = 8;
  FrameCounters cnt;
  Dram dram(sim);
  VoxelCache cache(sim, {64, 64, 64});
  for (int x = 0; x < 9; ++x) cache.access({4 * x, 0, 0}, {4 * x, 0, 0}, 0, dram, cnt);
  EXPECT_EQ(cnt.cache_evictions, 1u);
  EXPECT_EQ(cnt.cache_refetches, 0u);
  cache.access({0, 0, 0}, {0, 0, 0}, 0, dram, cnt);
  EXPECT_EQ(cnt.cache_brick_misses, 10u);
  EXPECT_EQ(cnt.cache_evictions, 2u);
  EXPECT_EQ(cnt.cache_refetches, 1u);
}

TEST(ScModel, TraceFileRecordsPipelineSignals) {
  if (sim_slot()) GTEST_SKIP() << "this process already elaborated without a trace";
  const std::string path = ::testing::TempDir() + "scmodel_trace.vcd";
  std::remove(path.c_str());
  SimConfig c;
  c.pipelines = 2;
  sim_slot() = std::make_unique<SimTop>(c, path);
  const SyntheticScene& s = loaded().scene;
  const dp::FrameRegs g =
      synthetic_frame(s, {5.3, 6.1, -2.0}, 6, 6, 0.5,
                      {ShadeMode::kNone, GradMode::kCentral, LeapMode::kPure, true});
  const FrameOut out = run_frame(sim(), loaded().map, g);
  EXPECT_EQ(out.rgba, reference_frame(s, g).rgba);
  EXPECT_EQ(out.counters.activations, out.counters.cycles + 1);  // one-cycle quantum
  sim_slot().reset();
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  // Hierarchical names become VCD scopes.
  EXPECT_NE(text.str().find("$scope module pipe1 $end"), std::string::npos);
  EXPECT_NE(text.str().find("rays_in_flight"), std::string::npos);
  EXPECT_NE(text.str().find("irq"), std::string::npos);
}

}  // namespace
}  // namespace leapcast::sc::test
