// The hardware driver over the SystemC device: the contract, the options, DMA only of what
// changed, and the skip-unit knob. One simulation per process (CTest runs each TEST alone).
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "../exact/test_scene.hpp"
#include "leapcast/hw/config.hpp"
#include "leapcast/hwdriver/hw_renderer.hpp"
#include "leapcast/hwdriver/sc_device.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/sc/rtl_units.hpp"
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
#include "leapcast/rtl/frame_top.hpp"
#endif

namespace leapcast::hwdriver {
namespace {

namespace r = hw::reg;

Camera inside_pipe(const exact::PipeScene& s) {
  Camera c;
  c.position = s.axis_start + (s.axis_end - s.axis_start) * 0.15;
  c.look_at = s.axis_end;
  c.up = {0.0, 1.0, 0.0};
  c.fov_y_deg = 80.0;
  return c;
}

TEST(HwDriver, DeviceContractOverTheSimulation) {
  ScDevice dev("systemc", sc::SimConfig{}, "");
  EXPECT_EQ(dev.read_reg(r::ID), r::ID_RESET);
  EXPECT_THROW(dev.write_reg(r::STATUS, 1), DeviceError);
  std::vector<std::byte> out(1000), back(1000);
  for (size_t i = 0; i < out.size(); ++i) out[i] = std::byte(i * 7);
  dev.dma_write(4096, out);
  dev.dma_read(4096, back);
  EXPECT_EQ(out, back);
  EXPECT_THROW(dev.dma_read(uint64_t(1) << 40, back), DeviceError);
  // No frame was started: the interrupt never comes, and the device says why. The wait is in
  // simulated time; the registers, not the timeout, show that nothing ran.
  dev.write_reg(r::CTRL, r::CTRL_IRQ_EN_MASK);
  EXPECT_FALSE(dev.wait_irq(std::chrono::microseconds(5)));
  EXPECT_EQ(dev.read_reg(r::STATUS) & (r::STATUS_BUSY_MASK | r::STATUS_DONE_MASK), 0u);
  EXPECT_EQ(dev.read_reg(r::IRQ_STATUS) & r::IRQ_STATUS_FRAME_DONE_MASK, 0u);
  EXPECT_EQ(dev.read_reg(r::CNT_RAYS), 0u);
}

// The message of the InputError `f` throws, or "" if it throws none.
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The device's configuration errors read like the backend parameters' ("<backend>: ..."), with
// the name of the renderer that asked.
TEST(HwDriver, DeviceErrorsNameTheBackend) {
  ScDevice dev("rtl", sc::SimConfig{}, "");
  sc::SimConfig bad;
  bad.pipelines = 0;
  EXPECT_EQ(input_error_of([&] { dev.configure(bad); }),
            "rtl: pipelines must be in [1, " + std::to_string(sc::kMaxPipelines) + "]");
  const std::string late_trace =
      "systemc: trace 'late.vcd' must be requested by the first hardware renderer of the "
      "process (the simulation is elaborated once)";
  EXPECT_EQ(input_error_of([] { ScDevice("systemc", sc::SimConfig{}, "late.vcd"); }), late_trace);
  RendererOptions traced;
  traced.params["trace"] = "late.vcd";
  EXPECT_EQ(input_error_of([&] { make_renderer("systemc", traced); }), late_trace);
  EXPECT_FALSE(std::filesystem::exists("late.vcd"));
}

TEST(HwDriver, OptionsAreCheckedByName) {
  RendererOptions bad;
  bad.params["pipelnes"] = "4";
  EXPECT_THROW(make_renderer("systemc", bad), InputError);
  RendererOptions range;
  range.params["pipelines"] = "0";
  EXPECT_THROW(make_renderer("systemc", range), InputError);
  RendererOptions onoff;
  onoff.params["skip_unit"] = "maybe";
  EXPECT_THROW(make_renderer("systemc", onoff), InputError);
  RendererOptions ok;
  ok.params = {{"pipelines", "2"}, {"rays_in_flight", "8"}, {"banks", "4"}, {"clock_mhz", "100"}};
  EXPECT_EQ(make_renderer("systemc", ok)->name(), "systemc");
}

TEST(HwDriver, DmaOnlyWhatChangedAndCountersArrive) {
  const exact::PipeScene s = exact::make_pipe_scene(32, 40, 1.0, 1.0, 11.0);
  auto hw = make_renderer("systemc");
  hw->set_volume(s.volume);
  hw->set_distance_field(s.field);
  Effects fx;
  fx.shading = Shading::kPhong;
  hw->set_effects(fx);
  const Camera cam = inside_pipe(s);
  const Frame first = hw->render(cam, 24, 24);
  EXPECT_GT(first.stats.counters.at("dma_in_bytes"), 0.0);
  EXPECT_GT(first.stats.counters.at("cycles"), 0.0);
  EXPECT_EQ(first.stats.counters.at("rays"), 24.0 * 24.0);
  EXPECT_EQ(first.stats.rays, 576u);
  EXPECT_GT(first.stats.counters.at("frame_time_ms"), 0.0);
  const Frame second = hw->render(cam, 24, 24);
  EXPECT_EQ(second.stats.counters.at("dma_in_bytes"), 0.0);
  EXPECT_EQ(second.image.rgba, first.image.rgba);
  hw->set_transfer_function(transfer_function_preset("biopsy"));
  const Frame third = hw->render(cam, 24, 24);
  EXPECT_EQ(third.stats.counters.at("dma_in_bytes"), double(4096 * 8));  // the LUT only
}

TEST(HwDriver, WithoutTheSkipUnitTheDeviceRendersPure) {
  const exact::PipeScene s = exact::make_pipe_scene(32, 40, 1.0, 1.0, 11.0);
  RendererOptions off;
  off.params["skip_unit"] = "off";
  auto with = make_renderer("systemc");
  auto without = make_renderer("systemc", off);
  for (auto* r : {with.get(), without.get()}) {
    r->set_volume(s.volume);
    r->set_distance_field(s.field);
  }
  const Camera cam = inside_pipe(s);
  const Frame a = with->render(cam, 20, 20);
  const Frame b = without->render(cam, 20, 20);
  EXPECT_EQ(a.stats.leap_status, "valid");
  EXPECT_EQ(b.stats.leap_status, "no-skip-unit");
  EXPECT_EQ(b.stats.leaps, 0u);
  EXPECT_EQ(a.image.rgba, b.image.rgba);  // lossless leaping
  EXPECT_GT(b.stats.counters.at("cycles"), a.stats.counters.at("cycles"));
  EXPECT_EQ(b.stats.counters.at("unit.skip.built"), 0.0);
  // Fewer samples cost less energy: the skip unit's reads are cheaper than the samples they save.
  EXPECT_LT(a.stats.counters.at("energy.total_uj"), b.stats.counters.at("energy.total_uj"));
  EXPECT_EQ(b.stats.counters.at("energy.skip_decision_uj"), 0.0);
}

TEST(HwDriver, UnitLatenciesAreRunTimeKnobsOfTheCycleModelOnly) {
  const exact::PipeScene s = exact::make_pipe_scene(32, 40, 1.0, 1.0, 11.0);
  RendererOptions slow;
  slow.params["shade_cosine_cycles"] = "400";
  slow.params["rays_in_flight"] = "4";
  RendererOptions base;
  base.params["rays_in_flight"] = "4";
  auto a = make_renderer("systemc", base);
  auto b = make_renderer("systemc", slow);
  Effects fx;
  fx.shading = Shading::kPhong;
  for (auto* r : {a.get(), b.get()}) {
    r->set_volume(s.volume);
    r->set_distance_field(s.field);
    r->set_effects(fx);
  }
  const Frame fa = a->render(inside_pipe(s), 16, 16);
  const Frame fb = b->render(inside_pipe(s), 16, 16);
  EXPECT_EQ(fa.image.rgba, fb.image.rgba);  // timing only
  EXPECT_GT(fb.stats.counters.at("cycles"), fa.stats.counters.at("cycles"));
  EXPECT_EQ(fb.stats.counters.at("lat.shade_cosine_cycles"), 400.0);
  EXPECT_EQ(fa.stats.counters.at("lat.shade_cosine_cycles"), double(hw::kShadeCosineCycles));
  RendererOptions zero;
  zero.params["shade_cycles"] = "0";
  EXPECT_THROW(make_renderer("systemc", zero), InputError);
  try {
    make_renderer("rtl", slow);
    ADD_FAILURE() << "the rtl backend took a latency its RTL does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shade_cosine_cycles=400"), std::string::npos) << e.what();
  }
}

TEST(HwDriver, StatsPriceTheFrameFromItsCounters) {
  const exact::PipeScene s = exact::make_pipe_scene(32, 40, 1.0, 1.0, 11.0);
  auto hw = make_renderer("systemc");
  hw->set_volume(s.volume);
  hw->set_distance_field(s.field);
  const Frame f = hw->render(inside_pipe(s), 16, 16);
  const auto& c = f.stats.counters;
  double parts = 0;
  for (const auto& [name, v] : c) {
    if (name.rfind("energy.", 0) == 0 && name != "energy.total_uj" && name != "energy.dma_uj") {
      parts += v;
    }
  }
  EXPECT_GT(c.at("energy.total_uj"), 0.0);
  EXPECT_NEAR(parts, c.at("energy.total_uj"), 1e-9 * c.at("energy.total_uj"));
  EXPECT_DOUBLE_EQ(c.at("energy.dma_uj"), c.at("dma_in_bytes") * hw::energy::kDmaByte * 1e-6);
  EXPECT_DOUBLE_EQ(
      c.at("energy.voxel_read_uj"),
      (c.at("mem.voxel_reads") + c.at("mem.gradient_reads")) * hw::energy::kVoxelRead * 1e-6);
  EXPECT_DOUBLE_EQ(c.at("bytes.voxel"), 2 * (c.at("mem.voxel_reads") + c.at("mem.gradient_reads")));
  EXPECT_DOUBLE_EQ(c.at("bytes.fb"), 16 * 16 * 4);
  EXPECT_DOUBLE_EQ(c.at("bytes_per_sample"), c.at("bytes.total") / double(f.stats.samples));
  EXPECT_NEAR(c.at("bw.total_gbs"), c.at("bytes.total") * c.at("fps_modelled") * 1e-9, 1e-12);
}

TEST(HwDriver, RtlFrameTopRendersTheSystemcFrame) {
  RendererOptions on_systemc;
  on_systemc.params["rtl_top"] = "frame";
  EXPECT_THROW(make_renderer("systemc", on_systemc), InputError);
  RendererOptions bogus;
  bogus.params["rtl_top"] = "board";
  EXPECT_THROW(make_renderer("rtl", bogus), InputError);
  if (!sc::rtl_units_available()) GTEST_SKIP() << "no Verilated RTL in this build";
  RendererOptions too_wide;
  too_wide.params = {{"rtl_top", "frame"}, {"pipelines", "8"}};
  EXPECT_THROW(make_renderer("rtl", too_wide), InputError);
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
  // Waves, prefetch boxes up to the build's and a device without skip units are mirrored; more
  // prefetch boxes than the build has are refused, not ignored.
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"ray_wave_sync", "on"},
           {"cache_prefetch_bricks", std::to_string(rtl::kFrameTopMaxPrefetchBricks)},
           {"skip_unit", "off"}}) {
    SCOPED_TRACE(name);
    RendererOptions mirrored;
    mirrored.params = {{"rtl_top", "frame"}, {"memory", "cache"}, {name, value}};
    EXPECT_NO_THROW(make_renderer("rtl", mirrored));
  }
  RendererOptions too_far;
  too_far.params = {{"rtl_top", "frame"},
                    {"memory", "cache"},
                    {"cache_prefetch_bricks", std::to_string(rtl::kFrameTopMaxPrefetchBricks + 1)}};
  EXPECT_THROW(make_renderer("rtl", too_far), InputError);
#endif
  // The VolumePro design's knobs are mirrored; one slot more than the build has is not.
  RendererOptions volumepro;
  volumepro.params = {{"rtl_top", "frame"},   {"memory", "cache"},       {"ray_tile", "16"},
                      {"ray_tile_rows", "8"}, {"rays_in_flight", "128"}, {"dram_brick_order", "1"}};
  EXPECT_NO_THROW(make_renderer("rtl", volumepro));
  RendererOptions too_many_slots;
  too_many_slots.params = {{"rtl_top", "frame"},
                           {"rays_in_flight", std::to_string(hw::kRtlRaySlots + 1)}};
  EXPECT_THROW(make_renderer("rtl", too_many_slots), InputError);

  const exact::PipeScene s = exact::make_pipe_scene(32, 40, 1.0, 1.0, 11.0);
  const std::string fst =
      (std::filesystem::temp_directory_path() / "leapcast_hw_driver_frame_top.fst").string();
  std::filesystem::remove(fst);
  RendererOptions frame;
  frame.params = {{"rtl_top", "frame"}, {"trace", fst}};
  auto rtl = make_renderer("rtl", frame);
  auto systemc = make_renderer("systemc");
  Effects fx;
  fx.shading = Shading::kPhong;
  for (auto* r : {rtl.get(), systemc.get()}) {
    r->set_volume(s.volume);
    r->set_distance_field(s.field);
    r->set_effects(fx);
  }
  const Camera cam = inside_pipe(s);
  const Frame a = rtl->render(cam, 20, 20);
  const Frame b = systemc->render(cam, 20, 20);
  EXPECT_EQ(a.image.rgba, b.image.rgba);
  EXPECT_EQ(a.stats.counters.at("cycles"), b.stats.counters.at("cycles"));
  EXPECT_EQ(a.stats.samples, b.stats.samples);
  EXPECT_EQ(a.stats.counters.at("rtl_top.frame"), 1.0);
  // Priced as the systemc frame is: the same traffic and energy.
  for (const char* name : {"bytes_per_sample", "energy.total_uj", "energy.dma_uj", "bytes.total",
                           "unit.shade.ops", "mem.spec_reads"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(a.stats.counters.at(name), b.stats.counters.at(name));
  }
  EXPECT_GT(a.stats.counters.at("energy.total_uj"), 0.0);
  EXPECT_GT(std::filesystem::file_size(fst), 0u);
  std::filesystem::remove(fst);
}

}  // namespace
}  // namespace leapcast::hwdriver
