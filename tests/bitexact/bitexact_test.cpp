// exact, systemc and rtl give byte-identical images and identical sample, leap and iteration
// counts on small phantom scenes. Each TEST is one scene and runs in its own process under
// CTest; systemc and rtl share the one elaborated simulation of that process.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/sc/rtl_units.hpp"
#include "test_phantoms.hpp"

namespace leapcast {
namespace {

using testing::make_orthographic;
using testing::orthographic_from_outside;
using testing::Prepared;

const Prepared& phantom(const std::string& kind) {
  return testing::prepared_phantom(kind);
}

struct Scene {
  std::string phantom = "colon";
  Effects effects;
  std::string tf = "wall";
  int size = 48;
  // Applied to the suggested camera.
  std::function<void(Camera&, const Prepared&)> camera;
};

Frame render(const std::string& backend, const Scene& s, const Prepared& p,
             const std::map<std::string, std::string>& extra = {}) {
  RendererOptions opt;
  if (backend != "exact") opt.params = {{"pipelines", "3"}, {"rays_in_flight", "8"}};
  if (backend != "exact") opt.params.insert(extra.begin(), extra.end());
  auto r = make_renderer(backend, opt);
  r->set_volume(p.volume);
  r->set_distance_field(p.field);
  r->set_transfer_function(transfer_function_preset(s.tf));
  r->set_effects(s.effects);
  Camera cam = p.camera;
  if (s.camera) s.camera(cam, p);
  return r->render(cam, s.size, s.size);
}

void expect_identical(const Scene& s) {
  const Prepared& p = phantom(s.phantom);
  const Frame ref = render("exact", s, p);
  std::vector<std::string> backends = {"systemc"};
  if (sc::rtl_units_available()) backends.push_back("rtl");
  for (const auto& b : backends) {
    const Frame f = render(b, s, p);
    EXPECT_EQ(f.image.rgba, ref.image.rgba) << b;
    EXPECT_EQ(f.stats.samples, ref.stats.samples) << b;
    EXPECT_EQ(f.stats.leaps, ref.stats.leaps) << b;
    EXPECT_EQ(f.stats.iterations, ref.stats.iterations) << b;
    EXPECT_EQ(f.stats.shaded, ref.stats.shaded) << b;
    EXPECT_EQ(f.stats.terminated_early, ref.stats.terminated_early) << b;
    EXPECT_EQ(f.stats.rays_hit, ref.stats.rays_hit) << b;
    EXPECT_EQ(f.stats.leap_status, ref.stats.leap_status) << b;
    EXPECT_DOUBLE_EQ(f.stats.empty_vox_sum, ref.stats.empty_vox_sum) << b;
  }
  // A scene that shows nothing would prove nothing.
  EXPECT_GT(ref.stats.shaded, 0u);
  if (!sc::rtl_units_available())
    GTEST_SKIP() << "no Verilated units in this build: rtl not compared";
}

Effects fx(Shading sh, LeapMode leap, Gradient g = Gradient::kCentral) {
  Effects e;
  e.shading = sh;
  e.leap = leap;
  e.gradient = g;
  return e;
}

TEST(BitExact, PipePureUnshaded) {
  expect_identical({"pipe", fx(Shading::kNone, LeapMode::kPure), "wall", 48, {}});
}

TEST(BitExact, PipeLeapPhong) {
  expect_identical({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 56, {}});
}

TEST(BitExact, PipeLeapDiffuseCellGradient) {
  expect_identical(
      {"pipe", fx(Shading::kDiffuse, LeapMode::kLossless, Gradient::kCell), "wall", 64, {}});
}

TEST(BitExact, ColonLeapPhong) {
  expect_identical({"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 64, {}});
}

TEST(BitExact, ColonPureDiffuse) {
  expect_identical({"colon", fx(Shading::kDiffuse, LeapMode::kPure), "wall", 48, {}});
}

TEST(BitExact, ColonTranslucentBiopsyWithoutTermination) {
  Effects e = fx(Shading::kPhong, LeapMode::kLossless);
  e.early_termination = 1.0;
  e.invalid_leap = InvalidLeapPolicy::kRebuild;
  expect_identical({"colon", e, "biopsy", 48, {}});
}

TEST(BitExact, ColonPaperLeap) {
  expect_identical({"colon", fx(Shading::kDiffuse, LeapMode::kPaper), "wall", 48, {}});
}

TEST(BitExact, PipeGrazingRaysAlongTheWall) {
  // Near the wall, looking along the pipe axis: rays run parallel to the wall just above it.
  expect_identical({"pipe", fx(Shading::kPhong, LeapMode::kLossless), "wall", 48,
                    [](Camera& c, const Prepared& p) {
                      const glm::dvec3 ext = glm::dvec3(p.volume->dims) * p.volume->spacing_mm;
                      const glm::dvec3 centre = p.volume->origin_mm + ext * 0.5;
                      c.position = {centre.x + 0.3 * ext.x, centre.y, p.volume->origin_mm.z + 4.0};
                      c.look_at = c.position + glm::dvec3{0.0, 0.0, 10.0};
                      c.up = {0.0, 1.0, 0.0};
                      c.fov_y_deg = 30.0;
                    }});
}

TEST(BitExact, PipeAxisAlignedFromOutsideTheVolume) {
  // Exactly along z from in front of the volume: direction components are 0 on the centre rays.
  expect_identical({"pipe", fx(Shading::kDiffuse, LeapMode::kLossless), "wall", 49,
                    [](Camera& c, const Prepared& p) {
                      const glm::dvec3 ext = glm::dvec3(p.volume->dims) * p.volume->spacing_mm;
                      const glm::dvec3 centre = p.volume->origin_mm + ext * 0.5;
                      c.position = {centre.x, centre.y, p.volume->origin_mm.z - 5.0};
                      c.look_at = {centre.x, centre.y, centre.z};
                      c.up = {0.0, 1.0, 0.0};
                      c.fov_y_deg = 60.0;
                    }});
}

TEST(BitExact, ColonOrthographicLeapPhong) {
  expect_identical({"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 48,
                    [](Camera& c, const Prepared&) { make_orthographic(c, 30.0); }});
}

TEST(BitExact, PipeOrthographicFromOutsideEverySampleShaded) {
  // VolumePro-like: parallel rays through the whole volume, a translucent TF, no termination.
  Effects e = fx(Shading::kPhong, LeapMode::kPure);
  e.early_termination = 1.0;
  expect_identical({"pipe", e, "biopsy", 40, orthographic_from_outside});
}

// The memory system changes when data arrives, never what arrives: every knob value gives
// exact's image and counts, including a cache too small for its working set and a starved DRAM.
void expect_identical_across_memory_knobs(const Scene& s) {
  const Prepared& p = phantom(s.phantom);
  const Frame ref = render("exact", s, p);
  ASSERT_GT(ref.stats.shaded, 0u);
  const std::vector<std::map<std::string, std::string>> knobs = {
      {{"memory", "banks"}, {"ray_tile", "8"}},
      {{"memory", "cache"}},
      {{"memory", "cache"}, {"ray_tile", "8"}, {"cache_prefetch", "off"}},
      {{"memory", "cache"},
       {"ray_tile", "4"},
       {"cache_bricks", "8"},
       {"cache_ways", "2"},
       {"dram_bytes_per_cycle", "1"},
       {"dram_banks", "1"},
       {"ray_end_early", "1"},
       {"cache_miss_slots", "2"}},
      {{"memory", "cache"},
       {"cache_brick_log2", "3"},
       {"cache_latency", "7"},
       {"cell_reuse", "off"},
       {"cache_miss_slots", "64"}},
      {{"memory", "cache"},
       {"ray_tile", "8"},
       {"ray_tile_rows", "2"},
       {"dram_brick_order", "1"},
       {"cache_prefetch_bricks", "3"},
       {"dram_banks", "2"},
       {"ray_wave_sync", "on"}},
      {{"memory", "banks"},
       {"ray_tile", "4"},
       {"ray_tile_rows", "8"},
       {"ray_wave_sync", "on"},
       {"ray_end_early", "1"}},
  };
  double banks_cycles = 0.0;
  for (const auto& k : knobs) {
    std::string label;
    for (const auto& [n, v] : k) label += n + "=" + v + " ";
    const Frame f = render("systemc", s, p, k);
    EXPECT_EQ(f.image.rgba, ref.image.rgba) << label;
    EXPECT_EQ(f.stats.samples, ref.stats.samples) << label;
    EXPECT_EQ(f.stats.leaps, ref.stats.leaps) << label;
    EXPECT_EQ(f.stats.iterations, ref.stats.iterations) << label;
    EXPECT_EQ(f.stats.shaded, ref.stats.shaded) << label;
    EXPECT_EQ(f.stats.rays_hit, ref.stats.rays_hit) << label;
    EXPECT_EQ(f.stats.terminated_early, ref.stats.terminated_early) << label;
    const bool cache = k.at("memory") == "cache";
    const double accesses = f.stats.counters.at("mem.cache_access_hits") +
                            f.stats.counters.at("mem.cache_access_misses");
    if (cache) {
      EXPECT_GT(accesses, 0.0) << label;
      EXPECT_GT(f.stats.counters.at("mem.dram_bytes"), 0.0) << label;
      EXPECT_GT(f.stats.counters.at("mem.cache_access_hits"), 0.0) << label;
      EXPECT_NE(f.stats.counters.at("cycles"), banks_cycles) << label;
    } else {
      EXPECT_EQ(accesses, 0.0) << label;
      banks_cycles = f.stats.counters.at("cycles");
    }
  }
}

TEST(BitExact, MemoryKnobsColonLeapPhong) {
  expect_identical_across_memory_knobs(
      {"colon", fx(Shading::kPhong, LeapMode::kLossless), "wall", 40, {}});
}

TEST(BitExact, MemoryKnobsPipeOrthographicPureDiffuseCell) {
  Effects e = fx(Shading::kDiffuse, LeapMode::kPure, Gradient::kCell);
  e.early_termination = 1.0;
  expect_identical_across_memory_knobs(
      {"pipe", e, "biopsy", 32, [](Camera& c, const Prepared&) { make_orthographic(c, 40.0); }});
}

TEST(BitExact, ColonOpaqueAirFallsBackToPure) {
  expect_identical({"colon", fx(Shading::kNone, LeapMode::kLossless), "air-opaque", 48, {}});
}

TEST(BitExact, ColonTinyStepPhongCell) {
  Effects e = fx(Shading::kPhong, LeapMode::kLossless, Gradient::kCell);
  e.step_mm = 0.05;
  expect_identical({"colon", e, "wall", 48, {}});
}

TEST(BitExact, ColonHugeStepPure) {
  Effects e = fx(Shading::kPhong, LeapMode::kPure);
  e.step_mm = 2.0;
  expect_identical({"colon", e, "wall", 48, {}});
}

}  // namespace
}  // namespace leapcast
