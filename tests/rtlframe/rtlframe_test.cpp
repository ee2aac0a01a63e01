// The RTL frame top (rtl/leapcast_frame_top.sv, Verilated) against the SystemC cycle model and
// the exact backend on whole frames: the same frame cycles and counters as the cycle model, and
// the same image bytes as exact. Each TEST is one scene; the device knobs are pinned in the test
// so the comparison does not move with the defaults.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/cost/cost.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/program/device_images.hpp"
#include "leapcast/program/frame_program.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/rtl/frame_top.hpp"
#include "leapcast/sc/counters.hpp"
#include "leapcast/sc/frame_engine.hpp"
#include "leapcast/sc/units.hpp"
#include "test_phantoms.hpp"

namespace leapcast {
namespace {

using testing::make_orthographic;
using testing::orthographic_from_outside;
using testing::Prepared;

// "vpN": the N^3 pipe phantom of `leapcast bench --volumepro` (0.5 x 0.5 x 1 mm voxels, rays
// along z, one sample per slice); otherwise the shared prepared phantoms.
const Prepared& phantom(const std::string& kind) {
  if (kind.rfind("vp", 0) != 0) return testing::prepared_phantom(kind);
  static std::map<std::string, Prepared> cache;
  auto it = cache.find(kind);
  if (it != cache.end()) return it->second;
  prep::PhantomOptions o;
  o.kind = "pipe";
  const int n = std::stoi(kind.substr(2));
  o.dims = {n, n, n};
  o.threads = 2;
  prep::Phantom ph = prep::make_phantom(o);
  const prep::PrepResult pr = prep::prepare(ph.volume);
  Prepared out;
  out.volume = std::make_shared<Volume>(std::move(ph.volume));
  out.field = std::make_shared<DistanceField>(pr.field);
  out.camera = pr.camera;
  return cache.emplace(kind, std::move(out)).first->second;
}

// The orthographic camera of `leapcast bench --volumepro`: parallel rays along +z from 2 mm in
// front of the volume, the image covering its x-y face.
[[maybe_unused]] void volumepro_camera(Camera& c, const Prepared& p) {
  const glm::dvec3 ext = glm::dvec3(p.volume->dims) * p.volume->spacing_mm;
  const glm::dvec3 lo = p.volume->origin_mm - 0.5 * p.volume->spacing_mm;
  c.projection = Projection::kOrthographic;
  c.position = {lo.x + 0.5 * ext.x, lo.y + 0.5 * ext.y, lo.z - 2.0};
  c.look_at = c.position + glm::dvec3(0.0, 0.0, 1.0);
  c.up = {0.0, 1.0, 0.0};
  c.ortho_height_mm = ext.y;
}

// The VolumePro design of `leapcast bench --volumepro` (4 pipelines, the brick cache, 16 x 8 ray
// tiles, 128 rays in flight, Morton bricks, ray_end_early) and its effects: every sample Phong
// shaded with the central gradient, no leaping, no early termination, one sample per slice.
[[maybe_unused]] rtl::FrameTopConfig volumepro_dev() {
  rtl::FrameTopConfig c;
  c.pipelines = 4;
  c.rays_in_flight = 128;
  c.cache = true;
  c.ray_tile = 16;
  c.ray_tile_rows = 8;
  c.dram_brick_order = 1;
  c.ray_end_early = true;
  c.cache_miss_slots = 32;  // as leapcast bench --volumepro
  return c;
}
[[maybe_unused]] Effects volumepro_fx(const Prepared& p) {
  Effects e;
  e.shading = Shading::kPhong;
  e.gradient = Gradient::kCentral;
  e.leap = LeapMode::kPure;
  e.early_termination = 1.0;
  e.step_mm = p.volume->spacing_mm.z;
  return e;
}

struct Scene {
  std::string phantom = "pipe";
  Effects effects;
  std::string tf = "wall";
  int size = 32;
  rtl::FrameTopConfig dev;
  std::function<void(Camera&, const Prepared&)> camera;
};

Effects fx(Shading sh, LeapMode leap, Gradient g = Gradient::kCentral) {
  Effects e;
  e.shading = sh;
  e.leap = leap;
  e.gradient = g;
  return e;
}

rtl::FrameTopConfig dev(int pipelines, int rays = 64) {
  rtl::FrameTopConfig c;
  c.pipelines = pipelines;
  c.rays_in_flight = rays;
  return c;
}

// memory=cache at the JSON's cache and DRAM defaults.
rtl::FrameTopConfig cache_dev(int pipelines, bool prefetch, int rays = 64) {
  rtl::FrameTopConfig c = dev(pipelines, rays);
  c.cache = true;
  c.cache_prefetch = prefetch;
  return c;
}

// The counters the cost model prices (model/cost), under their counter-window names.
cost::Counters priced(const sc::FrameCounters& c, bool cache) {
  cost::Counters out;
  for (const auto& [name, v] : sc::counter_list(c)) {
    if (name.rfind("mem.", 0) == 0 || (name.rfind("unit.", 0) == 0 && name.size() > 4 &&
                                       name.substr(name.size() - 4) == ".ops")) {
      out[name] = double(v);
    }
  }
  out["memory.cache"] = cache ? 1 : 0;
  return out;
}
// What the RTL frame top gives of them.
cost::Counters priced(const rtl::FrameTopResult& r, bool cache) {
  cost::Counters out = {{"memory.cache", cache ? 1 : 0},
                        {"mem.voxel_reads", double(r.voxel_reads)},
                        {"mem.gradient_reads", double(r.gradient_reads)},
                        {"mem.distance_reads", double(r.distance_reads)},
                        {"mem.lut_reads", double(r.lut_reads)},
                        {"mem.spec_reads", double(r.spec_reads)},
                        {"mem.fb_writes", double(r.fb_writes)},
                        {"mem.dram_bytes", double(r.dram_bytes)}};
  for (int s = 0; s < sc::kStageCount; ++s) {
    out[std::string("unit.") + sc::stage_name(sc::Stage(s)) + ".ops"] =
        double(r.stage_ops[size_t(s)]);
  }
  return out;
}

// The priced counters, and the energy and traffic the cost model derives from them, equal.
void compare_priced(const rtl::FrameTopResult& r, const sc::FrameCounters& sc_cnt, bool cache) {
  const cost::Counters rc = priced(r, cache);
  const cost::Counters all = priced(sc_cnt, cache);
  for (const auto& [name, v] : rc) {
    const auto it = all.find(name);
    ASSERT_NE(it, all.end()) << name;
    EXPECT_EQ(v, it->second) << name;
  }
  // The SystemC side's other counters (bank conflicts, reuses, ...) price nothing.
  cost::Counters sc_only = all;
  for (const auto& [name, v] : rc) sc_only.erase(name);
  const cost::FrameEnergy re = cost::frame_energy(rc), se = cost::frame_energy(all);
  const cost::FrameEnergy missing = cost::frame_energy(sc_only);
  EXPECT_EQ(missing.total_pj, 0.0) << "a priced counter the RTL frame top does not give";
  EXPECT_EQ(re.total_pj, se.total_pj);
  EXPECT_EQ(cost::frame_traffic(rc).total(), cost::frame_traffic(all).total());
  EXPECT_GT(re.total_pj, 0.0);
  std::printf("rtlframe %s: priced: %.1f pJ/sample, %.2f bytes/sample (systemc %.1f, %.2f)\n",
              ::testing::UnitTest::GetInstance()->current_test_info()->name(),
              re.total_pj / double(r.samples), cost::frame_traffic(rc).total() / double(r.samples),
              se.total_pj / double(sc_cnt.samples),
              cost::frame_traffic(all).total() / double(sc_cnt.samples));
}

// `fst` non-empty: the RTL's waveform goes there.
void compare(const Scene& s, const std::string& fst = {}) {
  const Prepared& p = phantom(s.phantom);
  Camera cam = p.camera;
  if (s.camera) s.camera(cam, p);

  // The device images and registers, compiled as the driver compiles them.
  const dp::DatapathConfig dcfg{};
  program::DeviceImages images(dcfg, "rtlframe_test");
  images.set_volume(p.volume);
  images.set_distance_field(p.field);
  images.set_transfer_function(transfer_function_preset(s.tf));
  images.set_effects(s.effects);
  images.prepare(s.dev.skip_unit);
  const program::FrameProgram fp =
      program::compile_frame(*images.volume(), cam, s.size, s.size, images.effects(),
                             images.lighting(), images.plan(), dcfg);
  const bool leap = images.plan().mode != LeapMode::kPure;
  const dp::DeviceMemory mem = program::device_memory(
      images.voxels(), leap ? &images.ds() : nullptr, images.lut(), images.spec());
  const size_t bytes = size_t(s.size) * size_t(s.size) * 4;

  // The SystemC model's frame engine (the cycle model the accelerator runs per frame).
  auto units = sc::make_cpp_units();
  sc::FrameSetup setup;
  setup.regs = fp.regs;
  setup.mem = mem;
  std::vector<uint8_t> sc_fb(bytes, 0);
  setup.framebuffer = sc_fb.data();
  setup.units = units.get();
  setup.sim = rtl::sim_config(s.dev);
  sc::FrameCounters sc_cnt;
  {
    sc::FrameEngine engine(setup, sc_cnt);
    while (!engine.done()) engine.advance(1u << 20);
    engine.finish();
  }

  std::vector<uint8_t> rtl_fb(bytes, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const rtl::FrameTopResult r = rtl::run_frame_top(fp.regs, mem, s.dev, rtl_fb.data(), fst);
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The exact backend's image.
  auto ex = make_renderer("exact", {});
  ex->set_volume(p.volume);
  ex->set_distance_field(p.field);
  ex->set_transfer_function(transfer_function_preset(s.tf));
  // A device without skip units renders a leap request pure (DeviceImages::prepare).
  Effects ref_fx = s.effects;
  if (!s.dev.skip_unit) ref_fx.leap = LeapMode::kPure;
  ex->set_effects(ref_fx);
  const Frame ref = ex->render(cam, s.size, s.size);

  const double diff = 100.0 * (double(r.cycles) - double(sc_cnt.cycles)) / double(sc_cnt.cycles);
  std::printf(
      "rtlframe %s: systemc %llu cycles, rtl %llu cycles (%+.3f %%), samples %llu, "
      "shaded %llu, leaps %llu; rtl simulated %llu cycles in %.2f s wall, %.2f s CPU "
      "(%.3f M cycles per CPU second); rtl %.4f samples per pipeline per clock\n",
      ::testing::UnitTest::GetInstance()->current_test_info()->name(),
      (unsigned long long)sc_cnt.cycles, (unsigned long long)r.cycles, diff,
      (unsigned long long)r.samples, (unsigned long long)r.shaded, (unsigned long long)r.leaps,
      (unsigned long long)r.simulated_cycles, secs, cpu, double(r.simulated_cycles) / cpu * 1e-6,
      double(r.samples) / (double(r.cycles) * s.dev.pipelines));

  EXPECT_EQ(r.cycles, sc_cnt.cycles);
  EXPECT_EQ(r.rays, sc_cnt.rays);
  EXPECT_EQ(r.iterations, sc_cnt.iterations);
  EXPECT_EQ(r.samples, sc_cnt.samples);
  EXPECT_EQ(r.shaded, sc_cnt.shaded);
  EXPECT_EQ(r.leaps, sc_cnt.leaps);
  EXPECT_EQ(r.hit_steps, sc_cnt.hit_steps);
  EXPECT_EQ(r.rays_hit, sc_cnt.rays_hit);
  EXPECT_EQ(r.terminated, sc_cnt.terminated);
  compare_priced(r, sc_cnt, s.dev.cache);
  if (s.dev.cache) {
    // The same cache behaviour, brick for brick, and the same DRAM traffic.
    std::printf(
        "rtlframe %s: cache bricks hit %llu / missed %llu (systemc %llu / %llu), "
        "accesses hit %llu / missed %llu, prefetches %llu, DRAM %llu bytes\n",
        ::testing::UnitTest::GetInstance()->current_test_info()->name(),
        (unsigned long long)r.cache_brick_hits, (unsigned long long)r.cache_brick_misses,
        (unsigned long long)sc_cnt.cache_brick_hits, (unsigned long long)sc_cnt.cache_brick_misses,
        (unsigned long long)r.cache_access_hits, (unsigned long long)r.cache_access_misses,
        (unsigned long long)r.cache_prefetches, (unsigned long long)r.dram_bytes);
    EXPECT_EQ(r.cache_brick_hits, sc_cnt.cache_brick_hits);
    EXPECT_EQ(r.cache_brick_misses, sc_cnt.cache_brick_misses);
    EXPECT_EQ(r.cache_access_hits, sc_cnt.cache_access_hits);
    EXPECT_EQ(r.cache_access_misses, sc_cnt.cache_access_misses);
    EXPECT_EQ(r.cache_prefetches, sc_cnt.cache_prefetches);
    EXPECT_EQ(r.dram_bytes, sc_cnt.dram_bytes);
    EXPECT_EQ(r.dram_row_hits, sc_cnt.dram_row_hits);
    EXPECT_EQ(r.dram_row_misses, sc_cnt.dram_row_misses);
    EXPECT_GT(r.cache_brick_misses, 0u);
    EXPECT_GT(r.cache_brick_hits, 0u);
    if (s.dev.cache_miss_slots > 0) {
      // The scene must exercise the miss slots (the model counts them; the RTL's cycles follow).
      std::printf("rtlframe %s: misses parked %llu, second turns %llu (systemc %llu, %llu)\n",
                  ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                  (unsigned long long)r.cache_miss_parks, (unsigned long long)r.cache_replays,
                  (unsigned long long)sc_cnt.cache_miss_parks,
                  (unsigned long long)sc_cnt.cache_replays);
      EXPECT_GT(sc_cnt.cache_miss_parks, 0u);
      EXPECT_EQ(r.cache_miss_parks, sc_cnt.cache_miss_parks);
      EXPECT_EQ(r.cache_replays, sc_cnt.cache_replays);
    }
    EXPECT_EQ(r.dram_bus_cycles, sc_cnt.dram_bus_cycles);
    EXPECT_EQ(r.dram_bank_wait_cycles, sc_cnt.dram_bank_wait_cycles);
    EXPECT_EQ(r.dram_bus_wait_cycles, sc_cnt.dram_bus_wait_cycles);
  }
  EXPECT_EQ(rtl_fb, sc_fb);
  ASSERT_EQ(ref.image.rgba.size(), bytes);
  EXPECT_TRUE(std::equal(rtl_fb.begin(), rtl_fb.end(), ref.image.rgba.begin()))
      << "rtl image differs from exact";
  EXPECT_EQ(r.samples, ref.stats.samples);
  // A scene that shows nothing would prove nothing.
  EXPECT_GT(r.shaded, 0u);
}

#ifndef LEAPCAST_RTLFRAME_FULL

TEST(RtlFrame, PipePureUnshadedOnePipeline) {
  compare({"pipe", fx(Shading::kNone, LeapMode::kPure), "wall", 24, dev(1), {}});
}

TEST(RtlFrame, PipeLosslessUnshaded) {
  compare({"pipe", fx(Shading::kNone, LeapMode::kLossless), "wall", 32, dev(4), {}});
}

TEST(RtlFrame, PipePaperLeapDiffuse) {
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kPaper), "wall", 32, dev(2), {}});
}

TEST(RtlFrame, PipeLosslessPhongCentral) {
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 32, dev(4), {}});
}

TEST(RtlFrame, PipeLosslessDiffuseCellGradient) {
  compare({"pipe",
           fx(Shading::kDiffuse, LeapMode::kLossless, Gradient::kCell),
           "wall",
           40,
           dev(3),
           {}});
}

TEST(RtlFrame, PipePurePhongSixNeighbourFetches) {
  rtl::FrameTopConfig d = dev(2);
  d.gradient_block = false;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 24, d, {}});
}

TEST(RtlFrame, ColonLosslessPhongTerminated) {
  compare({"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 32, dev(4), {}});
}

TEST(RtlFrame, ColonTranslucentNoTermination) {
  Effects e = fx(Shading::kDiffuse, LeapMode::kPure);
  e.early_termination = 1.0;
  compare({"colon", e, "biopsy", 12, dev(1, 16), {}});
}

TEST(RtlFrame, PipeAxisAlignedRays) {
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 33, dev(4),
           [](Camera& c, const Prepared& p) {
             const glm::dvec3 ext = glm::dvec3(p.volume->dims) * p.volume->spacing_mm;
             const glm::dvec3 centre = p.volume->origin_mm + ext * 0.5;
             c.position = {centre.x, centre.y, p.volume->origin_mm.z - 5.0};
             c.look_at = {centre.x, centre.y, centre.z};
             c.up = {0.0, 1.0, 0.0};
             c.fov_y_deg = 60.0;
           }});
}

TEST(RtlFrame, PipeFewBanksTwoPortsFewSlots) {
  rtl::FrameTopConfig d = dev(3, 8);
  d.banks = 2;
  d.mem_ports = 2;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 28, d, {}});
}

TEST(RtlFrame, ColonPaperUnshadedNoCellReuse) {
  rtl::FrameTopConfig d = dev(2);
  d.cell_reuse = false;
  d.voxel_mem_latency = 7;
  d.ds_mem_latency = 3;
  d.lut_latency = 2;
  compare({"colon", fx(Shading::kNone, LeapMode::kPaper), "wall", 32, d, {}});
}

// memory=cache: the brick caches over the SystemC model's DRAM timing.
TEST(RtlFrame, CachePipeLosslessPhongFusedNoPrefetch) {
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 32, cache_dev(4, false), {}});
}

TEST(RtlFrame, CachePipePurePhongFused) {
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 32, cache_dev(4, true), {}});
}

TEST(RtlFrame, CacheColonLosslessDiffuseFused) {
  compare(
      {"colon", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 32, cache_dev(2, true), {}});
}

TEST(RtlFrame, CachePipeUnshadedOnePipeline) {
  compare({"pipe", fx(Shading::kNone, LeapMode::kPure), "wall", 24, cache_dev(1, true), {}});
}

TEST(RtlFrame, CacheColonPaperCellGradientSmallCache) {
  // 64 bricks in 4 ways: evictions, and lines re-allocated while their fills are in flight.
  rtl::FrameTopConfig d = cache_dev(3, true, 32);
  d.cache_bricks = 64;
  d.cache_ways = 4;
  d.dram_bytes_per_cycle = 8;
  d.cache_latency = 3;
  compare({"colon", fx(Shading::kDiffuse, LeapMode::kPaper, Gradient::kCell), "wall", 32, d, {}});
}

TEST(RtlFrame, CachePipeLargeBricksNoCellReuse) {
  rtl::FrameTopConfig d = cache_dev(2, true);
  d.brick_log2 = 3;
  d.cell_reuse = false;
  d.cache_ways = 2;
  d.cache_bricks = 64;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 28, d, {}});
}

TEST(RtlFrame, CachePipeTiles8PhongFused) {
  rtl::FrameTopConfig d = cache_dev(4, true);
  d.ray_tile = 8;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 36, d, {}});
}

TEST(RtlFrame, CacheColonTiles5EdgeTilesFewSlots) {
  // 5 x 5 tiles on a 27-pixel image: partial tiles at the right and bottom edges.
  rtl::FrameTopConfig d = cache_dev(3, true, 16);
  d.ray_tile = 5;
  compare({"colon", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 27, d, {}});
}

TEST(RtlFrame, CacheWaveform) {
  // The FST holds the RTL's own signals, the caches' among them (u_cache: lines, ranks, fills).
  const std::string fst =
      (std::filesystem::temp_directory_path() / "leapcast_rtlframe_cache.fst").string();
  std::filesystem::remove(fst);
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 8, cache_dev(2, true), {}},
          fst);
  ASSERT_TRUE(std::filesystem::exists(fst));
  EXPECT_GT(std::filesystem::file_size(fst), 0u);
}

TEST(RtlFrame, BanksPipeTiles4) {
  rtl::FrameTopConfig d = dev(2);
  d.ray_tile = 4;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 30, d, {}});
}

// The tile cursor's carries: 16 x 4 tiles on a 10-pixel image are one tile across, so the step
// of 4 pipelines is 4 whole tile rows; of the 3 tiles pipeline 3 gets none, and the waves start
// each pipeline's rays from the cursor in one cycle.
TEST(RtlFrame, BanksTilesWiderThanImageIdlePipelineWaves) {
  rtl::FrameTopConfig d = dev(4, 16);
  d.ray_tile = 16;
  d.ray_tile_rows = 4;
  d.ray_wave_sync = true;
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 10, d, {}});
}

// ray_end_early: the loop test in the write-backs of set-up, skip decision, classification
// and compositing; each path that can end a ray meets it (leaps past the end, transparent last
// samples, composited last samples), and the frames must still match cycle for cycle.
TEST(RtlFrame, EndEarlyPipeLosslessPhong) {
  rtl::FrameTopConfig d = dev(4);
  d.ray_end_early = true;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 28, d, {}});
}

TEST(RtlFrame, EndEarlyPipePaperTranslucent) {
  rtl::FrameTopConfig d = dev(2, 32);
  d.ray_end_early = true;
  Effects e = fx(Shading::kDiffuse, LeapMode::kPaper);
  e.early_termination = 1.0;
  compare({"pipe", e, "biopsy", 20, d, {}});
}

TEST(RtlFrame, EndEarlyCachePurePhongTiles) {
  rtl::FrameTopConfig d = cache_dev(4, true);
  d.ray_tile = 8;
  d.ray_end_early = true;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 24, d, {}});
}

// cache_miss_slots: a miss parks its ray and the voxel port serves the next one; the fill hands
// the parked ray on (after its data came back, or before: a brick already in flight can arrive
// within the hit latency). Few slots: the misses that find them taken take a second turn.
TEST(RtlFrame, MissSlotsCachePurePhongTiles) {
  rtl::FrameTopConfig d = cache_dev(4, true);
  d.ray_tile = 8;
  d.ray_end_early = true;
  d.cache_miss_slots = 4;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 24, d, {}});
}

TEST(RtlFrame, MissSlotsCacheNoPrefetchOneSlot) {
  rtl::FrameTopConfig d = cache_dev(2, false);
  d.cache_miss_slots = 1;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 24, d, {}});
}

TEST(RtlFrame, MissSlotsCacheColonPaperSmallCache) {
  rtl::FrameTopConfig d = cache_dev(3, true, 32);
  d.cache_bricks = 64;
  d.cache_ways = 4;
  d.dram_bytes_per_cycle = 8;
  d.cache_latency = 3;
  d.cache_miss_slots = 2;
  compare({"colon", fx(Shading::kDiffuse, LeapMode::kPaper, Gradient::kCell), "wall", 20, d, {}});
}

// skip_unit=off: the driver plans a leap request as pure (DeviceImages::prepare), and the RTL
// renders that pure frame; its skip stages never issue.
TEST(RtlFrame, NoSkipUnitPipeLosslessAsPure) {
  rtl::FrameTopConfig d = dev(2, 32);
  d.skip_unit = false;
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 20, d, {}});
}

// cache_prefetch_bricks > 1: the cache walks that many prefetch boxes behind the access, each a
// brick further along the ray's main axis, in the model's order.
TEST(RtlFrame, PrefetchTwoBricksCachePurePhongTiles) {
  rtl::FrameTopConfig d = cache_dev(4, true);
  d.ray_tile = 8;
  d.cache_prefetch_bricks = 2;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 24, d, {}});
}

TEST(RtlFrame, PrefetchFourBricksMissSlots) {
  // Four boxes ahead, 256 bricks in 4 ways: up to 40 bricks a lookup, several in one set.
  rtl::FrameTopConfig d = cache_dev(3, true, 32);
  d.cache_prefetch_bricks = 4;
  d.cache_bricks = 256;
  d.cache_ways = 4;
  d.cache_miss_slots = 3;
  compare({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 16, d, {}});
}

// ray_wave_sync: a pipeline's rays start together once its last one is written back.
TEST(RtlFrame, WaveSyncCachePurePhongTiles) {
  rtl::FrameTopConfig d = cache_dev(4, true, 16);
  d.ray_tile = 8;
  d.ray_wave_sync = true;
  d.cache_miss_slots = 4;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 24, d, {}});
}

TEST(RtlFrame, WaveSyncBanksLosslessInterleaved) {
  rtl::FrameTopConfig d = dev(3, 16);
  d.ray_wave_sync = true;
  d.ray_end_early = true;
  compare({"colon", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 14, d, {}});
}

// The orthographic camera: the origin moves across the image (leapcast_ray_setup's origin steps).
TEST(RtlFrame, OrthoColonLosslessPhong) {
  compare({"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 32, dev(4),
           [](Camera& c, const Prepared&) { make_orthographic(c, 30.0); }});
}

TEST(RtlFrame, OrthoPipeFromOutsidePurePhongTranslucent) {
  Effects e = fx(Shading::kPhong, LeapMode::kPure);
  e.early_termination = 1.0;
  compare({"pipe", e, "biopsy", 16, dev(2, 32), orthographic_from_outside});
}

TEST(RtlFrame, OrthoCacheColonPaperDiffuseCellTiles) {
  rtl::FrameTopConfig d = cache_dev(3, true, 32);
  d.ray_tile = 6;
  d.ray_tile_rows = 3;
  compare({"colon", fx(Shading::kDiffuse, LeapMode::kPaper, Gradient::kCell), "wall", 26, d,
           [](Camera& c, const Prepared&) { make_orthographic(c, 40.0); }});
}

// The VolumePro design on the RTL (every VolumePro knob; the 64^3 frame is in rtlframe).
TEST(RtlFrame, VolumePro32) {
  const Prepared& p = phantom("vp32");
  compare({"vp32", volumepro_fx(p), "air-opaque", 32, volumepro_dev(), volumepro_camera});
}

#else

// The timing measurement: a whole 128 x 128 frame at the default device (4 pipelines, 64 rays
// in flight each).
TEST(RtlFrameFull, Colon128LosslessPhong) {
  compare({"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 128, dev(4), {}});
}

TEST(RtlFrameFull, Pipe128PurePhong) {
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 128, dev(4), {}});
}

// The brick cache with miss slots on a frame long enough for tile after tile to miss together.
TEST(RtlFrameFull, Pipe64CacheMissSlots) {
  rtl::FrameTopConfig d = cache_dev(4, true);
  d.ray_tile = 8;
  d.ray_end_early = true;
  d.cache_miss_slots = 32;
  compare({"pipe", fx(Shading::kPhong, LeapMode::kPure), "wall", 64, d, {}});
}

// The VolumePro design (leapcast bench --volumepro) on a 64^3 volume, 64^2 image.
TEST(RtlFrameFull, VolumePro64) {
  const Prepared& p = phantom("vp64");
  compare({"vp64", volumepro_fx(p), "air-opaque", 64, volumepro_dev(), volumepro_camera});
}

#endif

}  // namespace
}  // namespace leapcast
