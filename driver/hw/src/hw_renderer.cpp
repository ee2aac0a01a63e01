#include "leapcast/hwdriver/hw_renderer.hpp"

#include <chrono>
#include <limits>
#include <map>
#include <stdexcept>

#include "backends.hpp"
#include "leapcast/cost/cost.hpp"
#include "leapcast/dp/address.hpp"
#include "leapcast/dp/registers.hpp"
#include "leapcast/hw/config.hpp"
#include "leapcast/sc/counters.hpp"
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
#include "leapcast/rtl/frame_top.hpp"
#endif

namespace leapcast::hwdriver {

namespace r = hw::reg;

namespace {

constexpr uint64_t kPage = 4096;
constexpr uint64_t kLutBytes = (uint64_t(1) << hw::kLutEntriesLog2) * 8;
constexpr uint64_t kSpecBytes = ((uint64_t(1) << hw::kSpecLutLog2) + 1) * 4;
// Device time a frame may take before the driver gives up (a frame of the largest image at one
// pipeline takes well under this).
constexpr auto kFrameTimeout = std::chrono::seconds(100);

uint64_t round_up(uint64_t v, uint64_t to) {
  return (v + to - 1) / to * to;
}

uint64_t next_renderer_id() {
  static uint64_t id = 0;
  return ++id;
}

// The frame's price from its counters (model/cost): energy by action in uJ, memory traffic in
// bytes, bytes per sample and the bandwidth each memory needs at the modelled frame rate.
void add_cost_counters(std::map<std::string, double>& c, uint64_t samples) {
  const cost::FrameEnergy e = cost::frame_energy(c);
  for (const cost::EnergyPart& p : e.parts) c["energy." + p.action + "_uj"] = p.pj * 1e-6;
  c["energy.total_uj"] = e.total_pj * 1e-6;
  c["energy.dma_uj"] = e.dma_pj * 1e-6;
  const cost::Traffic t = cost::frame_traffic(c);
  const double fps = c["fps_modelled"];
  const std::pair<const char*, double> mems[] = {{"voxel", t.voxel}, {"distance", t.distance},
                                                 {"lut", t.lut},     {"spec", t.spec},
                                                 {"fb", t.fb},       {"total", t.total()}};
  for (const auto& [name, bytes] : mems) {
    c[std::string("bytes.") + name] = bytes;
    c[std::string("bw.") + name + "_gbs"] = bytes * fps * 1e-9;
  }
  // memory=cache: the bytes the DRAM behind the brick cache delivered (fills and prefetches);
  // bytes.voxel is then what the cache served the pipeline.
  const auto dram = c.find("mem.dram_bytes");
  if (dram != c.end()) {
    c["bytes.dram"] = dram->second;
    c["bw.dram_gbs"] = dram->second * fps * 1e-9;
  }
  c["bytes_per_sample"] = samples ? t.total() / double(samples) : 0.0;
  c["bank_bytes_per_sample"] = samples ? (t.voxel + t.distance) / double(samples) : 0.0;
}

// The rtl backend's units are Verilated with the latencies of leapcast_hw.json: a run-time
// latency would model a device other than the RTL.
sc::SimConfig checked_for(sc::UnitImpl impl, sc::SimConfig c) {
  const std::string changed = c.changed_unit_latency();
  if (impl == sc::UnitImpl::kRtl && !changed.empty()) {
    const size_t i = size_t(c.unit_latency_knob(changed) - c.unit_cycles.data());
    throw InputError("rtl backend: " + changed + "=" + std::to_string(c.unit_cycles[i]) +
                     " differs from the RTL's " + std::to_string(hw::kLatencies[i].value) +
                     " (change rtl/config/leapcast_hw.json and rebuild, or use the systemc "
                     "backend)");
  }
  return c;
}

}  // namespace

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The integer and on/off knobs of sc::SimConfig, one line each; SimConfig::validate() holds their
// ranges. A new knob is one line here.
struct IntKnob {
  const char* name;
  int sc::SimConfig::*field;
  const char* doc;
};
constexpr IntKnob kIntKnobs[] = {
    {"pipelines", &sc::SimConfig::pipelines, "ray pipelines"},
    {"rays_in_flight", &sc::SimConfig::rays_in_flight, "rays each pipeline keeps in flight"},
    {"voxel_mem_latency", &sc::SimConfig::voxel_mem_latency, "voxel bank read latency, cycles"},
    {"ds_mem_latency", &sc::SimConfig::ds_mem_latency, "distance bank read latency, cycles"},
    {"lut_latency", &sc::SimConfig::lut_latency, "LUT read latency, cycles"},
    {"banks", &sc::SimConfig::banks, "physical memory banks"},
    {"mem_ports", &sc::SimConfig::mem_ports, "reads per cycle per physical bank"},
    {"quantum", &sc::SimConfig::quantum, "SystemC time quantum, cycles"},
    {"ray_tile", &sc::SimConfig::ray_tile, "0: pixels interleaved over pipelines; N: N x N tiles"},
    {"ray_tile_rows", &sc::SimConfig::ray_tile_rows, "ray_tile=N: tiles this high (0: N)"},
    {"cache_bricks", &sc::SimConfig::cache_bricks, "memory=cache: bricks per pipeline cache"},
    {"cache_ways", &sc::SimConfig::cache_ways, "memory=cache: associativity"},
    {"cache_brick_log2", &sc::SimConfig::brick_log2, "memory=cache: log2 of the brick edge"},
    {"cache_latency", &sc::SimConfig::cache_latency, "memory=cache: hit latency, cycles"},
    {"dram_bytes_per_cycle", &sc::SimConfig::dram_bytes_per_cycle,
     "memory=cache: backing-store bytes per cycle"},
    {"dram_banks", &sc::SimConfig::dram_banks, "memory=cache: backing-store banks"},
    {"dram_row_bytes", &sc::SimConfig::dram_row_bytes, "memory=cache: backing-store row bytes"},
    {"dram_row_hit_cycles", &sc::SimConfig::dram_row_hit_cycles,
     "memory=cache: row-hit latency, cycles"},
    {"dram_row_miss_cycles", &sc::SimConfig::dram_row_miss_cycles,
     "memory=cache: row-miss latency, cycles"},
    {"dram_brick_order", &sc::SimConfig::dram_brick_order,
     "memory=cache: brick order in the backing store, 0 linear, 1 Morton"},
    {"cache_prefetch_bricks", &sc::SimConfig::cache_prefetch_bricks,
     "memory=cache: bricks prefetched ahead"},
    {"ray_end_early", &sc::SimConfig::ray_end_early,
     "1: a ray's end test also runs where its index moves, saving the ray-ending trip"},
    {"cache_miss_slots", &sc::SimConfig::cache_miss_slots,
     "memory=cache: miss slots, so a miss does not take a second lookup turn"},
};
struct SwitchKnob {
  const char* name;
  bool sc::SimConfig::*field;
  const char* doc;
};
constexpr SwitchKnob kSwitchKnobs[] = {
    {"skip_unit", &sc::SimConfig::skip_unit,
     "the device has a skip unit (without it, leap frames are rejected)"},
    {"cell_reuse", &sc::SimConfig::cell_reuse, "reuse the last cell's voxels"},
    {"gradient_block", &sc::SimConfig::gradient_block, "gradients from one block read"},
    {"cache_prefetch", &sc::SimConfig::cache_prefetch, "memory=cache: prefetch the next brick"},
    {"ray_wave_sync", &sc::SimConfig::ray_wave_sync, "rays of a tile start in waves"},
};

}  // namespace

std::vector<ParamSpec> hw_params() {
  const sc::SimConfig d;
  std::vector<ParamSpec> specs;
  for (const IntKnob& k : kIntKnobs)
    specs.push_back(int_param(k.name, d.*k.field, -kInf, kInf, k.doc));
  specs.push_back(int_param("clock_mhz", int(d.clock_mhz), -kInf, kInf, "device clock, MHz"));
  for (const SwitchKnob& k : kSwitchKnobs) specs.push_back(switch_param(k.name, d.*k.field, k.doc));
  ParamSpec memory = choice_param("memory", {"banks", "cache"},
                                  "the voxel memory: banks, or a brick cache over DRAM");
  memory.fallback = d.memory == sc::SimConfig::Memory::kCache ? "cache" : "banks";
  specs.push_back(std::move(memory));
  specs.push_back(text_param("trace", "",
                             "a VCD path (only on the first hardware renderer of a process); "
                             "with rtl_top=frame the frame top's FST"));
  specs.push_back(choice_param("rtl_top", {"units", "frame"},
                               "rtl only: the SystemC model with each datapath call on its "
                               "Verilated unit, or the whole frame on leapcast_frame_top"));
  for (const hw::NamedValue& l : hw::kLatencies) {
    specs.push_back(int_param(l.name, l.value, -kInf, kInf, "unit latency, cycles"));
  }
  return specs;
}

sc::SimConfig sim_config_from(const std::string& backend, const RendererOptions& options,
                              std::string* trace_path) {
  const ParamDict d(backend, hw_params(), options.params);
  sc::SimConfig c;
  for (const IntKnob& k : kIntKnobs) {
    if (d.has(k.name)) c.*k.field = d.get_int(k.name);
  }
  if (d.has("clock_mhz")) c.clock_mhz = d.get_int("clock_mhz");
  for (const SwitchKnob& k : kSwitchKnobs) {
    if (d.has(k.name)) c.*k.field = d.get_switch(k.name);
  }
  if (d.has("memory")) {
    c.memory = d.get_choice("memory") == "cache" ? sc::SimConfig::Memory::kCache
                                                 : sc::SimConfig::Memory::kBanks;
  }
  if (d.has("trace")) {
    const std::string t = d.get_text("trace");
    if (t.empty()) d.fail("trace needs a file path");
    if (trace_path) *trace_path = t;
  }
  if (d.has("rtl_top")) d.get_choice("rtl_top");  // applied by HwRenderer
  for (const hw::NamedValue& l : hw::kLatencies) {
    if (d.has(l.name)) *c.unit_latency_knob(l.name) = d.get_int(l.name);
  }
  d.report_unused();
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    d.fail(e.what());
  }
  return c;
}

namespace {
std::string backend_name(sc::UnitImpl impl) {
  return impl == sc::UnitImpl::kRtl ? "rtl" : "systemc";
}
bool frame_top_of(const RendererOptions& options) {
  for (const auto& [name, value] : options.params) {
    if (name == "rtl_top") return value == "frame";
  }
  return false;
}
// The SystemC model's VCD; with rtl_top=frame the trace is the frame top's FST instead.
std::string trace_of(const std::string& backend, const RendererOptions& options) {
  std::string t;
  sim_config_from(backend, options, &t);
  return frame_top_of(options) ? std::string() : t;
}
}  // namespace

HwRenderer::HwRenderer(sc::UnitImpl impl, const RendererOptions& options)
    : impl_(impl),
      sim_cfg_(checked_for(impl, sim_config_from(backend_name(impl), options, nullptr))),
      device_(backend_name(impl), sim_cfg_, trace_of(backend_name(impl), options)),
      id_(next_renderer_id()),
      images_(cfg_, backend_name(impl_)) {
  if (impl_ == sc::UnitImpl::kRtl) device_.select_units(impl_);  // fails early without RTL
  frame_top_ = frame_top_of(options);
  if (frame_top_) {
    if (impl_ != sc::UnitImpl::kRtl) {
      throw InputError("systemc: rtl_top applies to the rtl backend only");
    }
    sim_config_from(name(), options, &frame_trace_);
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
    if (sim_cfg_.pipelines > rtl::kFrameTopMaxPipelines ||
        sim_cfg_.rays_in_flight > rtl::kFrameTopMaxSlots) {
      throw InputError("rtl: rtl_top=frame is built for at most " +
                       std::to_string(rtl::kFrameTopMaxPipelines) + " pipelines and " +
                       std::to_string(rtl::kFrameTopMaxSlots) + " rays in flight");
    }
    if (sim_cfg_.cache_prefetch_bricks > rtl::kFrameTopMaxPrefetchBricks) {
      throw InputError("rtl: rtl_top=frame is built for cache_prefetch_bricks up to " +
                       std::to_string(rtl::kFrameTopMaxPrefetchBricks));
    }
#else
    throw InputError("rtl: rtl_top=frame needs a build with the Verilated RTL");
#endif
  }
}

std::string HwRenderer::name() const {
  return backend_name(impl_);
}

void HwRenderer::set_volume(std::shared_ptr<const Volume> volume) {
  images_.set_volume(std::move(volume));
}
void HwRenderer::set_distance_field(std::shared_ptr<const DistanceField> field) {
  images_.set_distance_field(std::move(field));
}
void HwRenderer::set_transfer_function(const TransferFunction& tf) {
  images_.set_transfer_function(tf);
}
void HwRenderer::set_lighting(const Lighting& lighting) {
  images_.set_lighting(lighting);
}
void HwRenderer::set_effects(const Effects& effects) {
  images_.set_effects(effects);
}

void HwRenderer::upload(const std::string& region, uint64_t version, uint64_t addr,
                        const void* data, size_t bytes) {
  // A tag unique to this renderer, image version and address: another renderer's DMA into the
  // shared device, or a moved region, forces a new copy.
  const std::string tag = std::to_string(id_) + ":" + std::to_string(version) + "@" +
                          std::to_string(addr) + "+" + std::to_string(bytes);
  if (device_.resident(region) == tag) return;
  device_.dma_write(addr, std::span<const std::byte>(static_cast<const std::byte*>(data), bytes));
  device_.set_resident(region, tag);
}

HwRenderer::Layout HwRenderer::layout(int width, int height) const {
  // 8 voxel banks, 8 distance banks, LUT, specular LUT, frame buffer.
  Layout m;
  m.stride = round_up(uint64_t(dp::bank_words(images_.voxels().dims)) * 2, kPage);
  m.vox = 0;
  m.ds = 8 * m.stride;
  m.lut = 16 * m.stride;
  m.spec = m.lut + round_up(kLutBytes, kPage);
  m.fb = m.spec + round_up(kSpecBytes, kPage);
  if (m.fb + uint64_t(width) * height * 4 > (uint64_t(1) << 32)) {
    throw InputError(name() + ": volume and image do not fit the 32-bit device address map");
  }
  return m;
}

uint64_t HwRenderer::upload_images(const Layout& m, bool leap, bool phong) {
  const uint64_t dma0 = device_.dma_bytes();
  for (int b = 0; b < 8; ++b) {
    const auto& bank = images_.voxels().banks[b];
    upload("vox" + std::to_string(b), images_.voxels_version(), m.vox + uint64_t(b) * m.stride,
           bank.data(), bank.size() * 2);
    if (leap) {
      const auto& d = images_.ds().banks[b];
      upload("ds" + std::to_string(b), images_.ds_version(), m.ds + uint64_t(b) * m.stride,
             d.data(), d.size() * 2);
    }
  }
  const auto& lut = images_.lut();
  const auto& spec = images_.spec();
  upload("lut", images_.lut_version(), m.lut, lut.data(), lut.size() * 8);
  if (phong) upload("spec", images_.spec_version(), m.spec, spec.data(), spec.size() * 4);
  return device_.dma_bytes() - dma0;
}

void HwRenderer::describe_frame(FrameStats& st, double cycles, uint64_t dma_in) const {
  st.counters["clock_mhz"] = sim_cfg_.clock_mhz;
  st.counters["pipelines"] = sim_cfg_.pipelines;
  st.counters["rays_in_flight"] = sim_cfg_.rays_in_flight;
  // The rest of the configuration, so a result names every knob's actual value.
  st.counters["banks"] = sim_cfg_.banks;
  st.counters["mem_ports"] = sim_cfg_.mem_ports;
  st.counters["voxel_mem_latency"] = sim_cfg_.voxel_mem_latency;
  st.counters["ds_mem_latency"] = sim_cfg_.ds_mem_latency;
  st.counters["lut_latency"] = sim_cfg_.lut_latency;
  st.counters["skip_unit"] = sim_cfg_.skip_unit ? 1 : 0;
  st.counters["cell_reuse"] = sim_cfg_.cell_reuse ? 1 : 0;
  st.counters["gradient_block"] = sim_cfg_.gradient_block ? 1 : 0;
  st.counters["memory.cache"] = sim_cfg_.memory == sc::SimConfig::Memory::kCache ? 1 : 0;
  st.counters["ray_tile"] = sim_cfg_.ray_tile;
  st.counters["cache_bricks"] = sim_cfg_.cache_bricks;
  st.counters["cache_brick_log2"] = sim_cfg_.brick_log2;
  st.counters["cache_miss_slots"] = sim_cfg_.cache_miss_slots;
  for (size_t i = 0; i < hw::kLatencies.size(); ++i) {
    st.counters[std::string("lat.") + hw::kLatencies[i].name] = sim_cfg_.unit_cycles[i];
  }
  st.counters["frame_time_ms"] = cycles / (sim_cfg_.clock_mhz * 1e3);
  st.counters["fps_modelled"] = cycles > 0 ? sim_cfg_.clock_mhz * 1e6 / cycles : 0.0;
  st.counters["dma_in_bytes"] = double(dma_in);
  add_cost_counters(st.counters, st.samples);
}

Frame HwRenderer::render(const Camera& camera, int width, int height) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!images_.volume()) throw std::logic_error(name() + ": render() called before set_volume()");
  images_.prepare(sim_cfg_.skip_unit);
  const LeapPlan& plan = images_.plan();
  const program::FrameProgram fp = program::compile_frame(
      *images_.volume(), camera, width, height, images_.effects(), images_.lighting(), plan, cfg_);
  const bool leap = plan.mode != LeapMode::kPure;
  const bool phong = fp.regs.flags.shading == dp::ShadeMode::kPhong;
  if (frame_top_) return render_frame_top(fp, plan, width, height, t0);

  const Layout m = layout(width, height);
  const uint64_t dma_in = upload_images(m, leap, phong);

  device_.configure(sim_cfg_);
  device_.select_units(impl_);
  for (const auto& [off, val] : dp::frame_register_writes(fp.regs)) device_.write_reg(off, val);
  device_.write_reg(r::VOX_BASE, uint32_t(m.vox));
  device_.write_reg(r::DS_BASE, uint32_t(m.ds));
  device_.write_reg(r::BANK_STRIDE, uint32_t(m.stride));
  device_.write_reg(r::LUT_BASE, uint32_t(m.lut));
  device_.write_reg(r::SPEC_BASE, uint32_t(m.spec));
  device_.write_reg(r::FB_BASE, uint32_t(m.fb));
  device_.write_reg(r::IRQ_STATUS, r::IRQ_STATUS_FRAME_DONE_MASK);
  const uint64_t deltas0 = device_.delta_cycles();
  const auto sim0 = std::chrono::steady_clock::now();
  device_.write_reg(r::CTRL, r::CTRL_IRQ_EN_MASK | r::CTRL_START_MASK);
  if (!device_.wait_irq(kFrameTimeout)) throw std::runtime_error(name() + ": frame timed out");
  const double sim_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sim0).count();
  const uint64_t deltas = device_.delta_cycles() - deltas0;
  const uint32_t status = device_.read_reg(r::STATUS);
  device_.write_reg(r::IRQ_STATUS, r::IRQ_STATUS_FRAME_DONE_MASK);
  if (status & r::STATUS_ERROR_MASK) {
    throw std::runtime_error(name() + ": the device rejected the frame");
  }

  Frame frame;
  frame.image = Image(width, height);
  device_.dma_read(m.fb, std::span<std::byte>(reinterpret_cast<std::byte*>(frame.image.rgba.data()),
                                              frame.image.rgba.size()));

  auto reg64 = [&](uint32_t lo) {
    return uint64_t(device_.read_reg(lo)) | uint64_t(device_.read_reg(lo + 4)) << 32;
  };
  FrameStats& st = frame.stats;
  describe_plan(st, name(), plan);
  st.rays = device_.read_reg(r::CNT_RAYS);
  st.rays_hit = device_.read_reg(r::CNT_RAYS_HIT);
  st.terminated_early = device_.read_reg(r::CNT_TERMINATED);
  st.iterations = reg64(r::CNT_ITER_LO);
  st.samples = reg64(r::CNT_SAMPLES_LO);
  st.shaded = reg64(r::CNT_SHADED_LO);
  st.leaps = reg64(r::CNT_LEAPS_LO);
  const uint64_t hit_steps = reg64(r::CNT_HIT_STEPS_LO);
  const uint64_t hit_t_q8 =
      plan.mode == LeapMode::kPaper ? hit_steps : hit_steps << hw::kPaperTFracBits;
  st.empty_vox_sum = double(hit_t_q8) / 256.0 * fp.step_mm / fp.mean_spacing_mm;

  // The full counter block, through the counter window.
  const uint32_t count = device_.read_reg(sc::kCounterCount);
  const std::vector<std::string> names = sc::counter_names();
  for (uint32_t k = 0; k < count && k < names.size(); ++k) {
    const uint32_t lo = sc::kCounterWindow + 8 * k;
    const uint64_t v = reg64(lo);
    // Per-pipeline entries beyond the configured pipelines are always zero: leave them out.
    if (names[k].rfind("pipe", 0) == 0) {
      const int p = std::stoi(names[k].substr(4));
      if (p >= sim_cfg_.pipelines) continue;
    }
    st.counters[names[k]] = double(v);
  }
  const double cycles = double(reg64(r::CNT_CYCLES_LO));
  describe_frame(st, cycles, dma_in);
  st.counters["sim.wall_s"] = sim_s;
  st.counters["sim.cycles_per_s"] = sim_s > 0 ? cycles / sim_s : 0.0;
  st.counters["sim.delta_cycles"] = double(deltas);
  st.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return frame;
}

Frame HwRenderer::render_frame_top(const program::FrameProgram& fp, const LeapPlan& plan, int width,
                                   int height, std::chrono::steady_clock::time_point t0) {
  Frame frame;
  frame.image = Image(width, height);
#ifdef LEAPCAST_HAVE_RTL_BRIDGE
  const bool leap = plan.mode != LeapMode::kPure;
  // The driver sends the images as for the systemc backend (dma_in_bytes); the harness's memory
  // model reads the same images from the host.
  const uint64_t dma_in =
      upload_images(layout(width, height), leap, fp.regs.flags.shading == dp::ShadeMode::kPhong);
  const dp::DeviceMemory mem = program::device_memory(
      images_.voxels(), leap ? &images_.ds() : nullptr, images_.lut(), images_.spec());
  const rtl::FrameTopConfig c = rtl::frame_top_config(sim_cfg_);
  const auto sim0 = std::chrono::steady_clock::now();
  const rtl::FrameTopResult r =
      rtl::run_frame_top(fp.regs, mem, c, frame.image.rgba.data(), frame_trace_);
  const double sim_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sim0).count();

  FrameStats& st = frame.stats;
  describe_plan(st, name(), plan);
  st.rays = r.rays;
  st.rays_hit = r.rays_hit;
  st.terminated_early = r.terminated;
  st.iterations = r.iterations;
  st.samples = r.samples;
  st.shaded = r.shaded;
  st.leaps = r.leaps;
  const uint64_t hit_t_q8 =
      plan.mode == LeapMode::kPaper ? r.hit_steps : r.hit_steps << hw::kPaperTFracBits;
  st.empty_vox_sum = double(hit_t_q8) / 256.0 * fp.step_mm / fp.mean_spacing_mm;
  // The RTL's counters and the harness's memory-word counts, under the SystemC model's names
  // (sc::FrameCounters), so that the frame is priced as the systemc backend's is.
  const double cycles = double(r.cycles);
  auto& n = st.counters;
  n["cycles"] = cycles;
  n["rtl_top.frame"] = 1;
  n["mem.voxel_reads"] = double(r.voxel_reads);
  n["mem.gradient_reads"] = double(r.gradient_reads);
  n["mem.distance_reads"] = double(r.distance_reads);
  n["mem.lut_reads"] = double(r.lut_reads);
  n["mem.spec_reads"] = double(r.spec_reads);
  n["mem.fb_writes"] = double(r.fb_writes);
  for (int s = 0; s < sc::kStageCount; ++s) {
    n[std::string("unit.") + sc::stage_name(sc::Stage(s)) + ".ops"] =
        double(r.stage_ops[size_t(s)]);
  }
  if (c.cache) {
    n["mem.cache_access_hits"] = double(r.cache_access_hits);
    n["mem.cache_access_misses"] = double(r.cache_access_misses);
    n["mem.cache_brick_hits"] = double(r.cache_brick_hits);
    n["mem.cache_brick_misses"] = double(r.cache_brick_misses);
    n["mem.cache_prefetches"] = double(r.cache_prefetches);
    n["mem.cache_miss_parks"] = double(r.cache_miss_parks);
    n["mem.cache_replays"] = double(r.cache_replays);
    n["mem.dram_bytes"] = double(r.dram_bytes);
    n["mem.dram_row_hits"] = double(r.dram_row_hits);
    n["mem.dram_row_misses"] = double(r.dram_row_misses);
    n["mem.dram_bank_wait_cycles"] = double(r.dram_bank_wait_cycles);
    n["mem.dram_bus_wait_cycles"] = double(r.dram_bus_wait_cycles);
    n["mem.dram_bus_cycles"] = double(r.dram_bus_cycles);
  }
  describe_frame(st, cycles, dma_in);
  n["sim.wall_s"] = sim_s;
  n["sim.cycles_per_s"] = sim_s > 0 ? double(r.simulated_cycles) / sim_s : 0.0;
#else
  (void)fp;
  (void)plan;
#endif
  frame.stats.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return frame;
}

}  // namespace leapcast::hwdriver

namespace leapcast {

std::unique_ptr<Renderer> make_systemc_renderer(const RendererOptions& options) {
  return std::make_unique<hwdriver::HwRenderer>(sc::UnitImpl::kCpp, options);
}

std::unique_ptr<Renderer> make_rtl_renderer(const RendererOptions& options) {
  return std::make_unique<hwdriver::HwRenderer>(sc::UnitImpl::kRtl, options);
}

std::vector<ParamSpec> hw_backend_params() {
  return hwdriver::hw_params();
}

}  // namespace leapcast
