#include "leapcast/sc/accelerator.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "leapcast/dp/registers.hpp"

namespace leapcast::sc {

namespace r = hw::reg;

namespace {

// The register file: every word up to the last register of the map (leapcast_hw.json).
constexpr uint32_t register_words() {
  uint32_t end = 0;
  for (const auto& info : hw::kRegisters) end = std::max(end, info.offset + 4);
  return end / 4;
}
constexpr uint32_t kRegWords = register_words();
constexpr uint64_t kMaxMemory = uint64_t(1) << 34;  // 16 GiB of device address space
constexpr uint64_t kLutBytes = (uint64_t(1) << hw::kLutEntriesLog2) * 8;
constexpr uint64_t kSpecBytes = ((uint64_t(1) << hw::kSpecLutLog2) + 1) * 4;

const hw::RegisterInfo* find_register(uint32_t offset) {
  for (const auto& info : hw::kRegisters) {
    if (info.offset == offset) return &info;
  }
  return nullptr;
}

uint32_t hw_config_word(const SimConfig& c) {
  return (uint32_t(c.pipelines) << r::HW_CONFIG_PIPELINES_SHIFT) |
         (uint32_t(c.banks) << r::HW_CONFIG_BANKS_SHIFT) |
         (uint32_t(c.rays_in_flight) << r::HW_CONFIG_RAYS_IN_FLIGHT_SHIFT);
}

}  // namespace

Accelerator::Accelerator(sc_core::sc_module_name name, const SimConfig& cfg, DatapathUnits* units)
    : sc_core::sc_module(name),
      clk("clk"),
      irq("irq"),
      reg_socket("reg_socket"),
      mem_socket("mem_socket"),
      cfg_(cfg),
      units_(units),
      regs_(kRegWords, 0) {
  cfg_.validate();
  if (!units_) throw std::invalid_argument("Accelerator needs a datapath unit implementation");
  for (const auto& info : hw::kRegisters) regs_[info.offset / 4] = info.reset;
  regs_[r::HW_CONFIG / 4] = hw_config_word(cfg_);
  counter_values_.assign(counter_names().size(), 0);
  reg_socket.register_b_transport(this, &Accelerator::b_transport_reg);
  mem_socket.register_b_transport(this, &Accelerator::b_transport_mem);
  SC_HAS_PROCESS(Accelerator);
  SC_CTHREAD(engine, clk.pos());
}

void Accelerator::configure(const SimConfig& cfg) {
  if (busy_ || start_pending_) throw std::logic_error("Accelerator::configure during a frame");
  cfg.validate();
  cfg_ = cfg;
  regs_[r::HW_CONFIG / 4] = hw_config_word(cfg_);
}

void Accelerator::set_units(DatapathUnits* units) {
  if (busy_ || start_pending_) throw std::logic_error("Accelerator::set_units during a frame");
  if (!units) throw std::invalid_argument("Accelerator needs a datapath unit implementation");
  units_ = units;
}

bool Accelerator::irq_pending() const {
  return (regs_[r::CTRL / 4] & r::CTRL_IRQ_EN_MASK) != 0 &&
         (regs_[r::IRQ_STATUS / 4] & r::IRQ_STATUS_FRAME_DONE_MASK) != 0;
}

uint32_t Accelerator::read_reg(uint32_t offset) const {
  if (offset == kCounterCount) return uint32_t(counter_values_.size());
  if (offset >= kCounterWindow && offset < kCounterWindow + 8 * counter_values_.size()) {
    const uint64_t v = counter_values_[(offset - kCounterWindow) / 8];
    return (offset & 4) ? uint32_t(v >> 32) : uint32_t(v);
  }
  if (offset == r::CTRL) {
    return regs_[offset / 4] & ~(r::CTRL_START_MASK | r::CTRL_SOFT_RESET_MASK);
  }
  return regs_[offset / 4];
}

bool Accelerator::write_reg(uint32_t offset, uint32_t value) {
  const hw::RegisterInfo* info = find_register(offset);
  if (!info || info->access == hw::Access::kRO) return false;
  uint32_t& reg = regs_[offset / 4];
  if (offset == r::CTRL) {
    reg = value & r::CTRL_IRQ_EN_MASK;
    if (value & r::CTRL_SOFT_RESET_MASK) {
      abort_ = busy_;
      start_pending_ = false;
      regs_[r::STATUS / 4] = 0;
      regs_[r::IRQ_STATUS / 4] = 0;
      counters_ = FrameCounters{};
      publish_counters();
    } else if ((value & r::CTRL_START_MASK) && !busy_) {
      start_pending_ = true;
    }
    return true;
  }
  if (info->access == hw::Access::kW1C) {
    reg &= ~value;
    return true;
  }
  reg = value;
  return true;
}

void Accelerator::b_transport_reg(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  const uint64_t addr = trans.get_address();
  if (trans.get_data_length() != 4 || trans.get_byte_enable_ptr() || (addr & 3) != 0 ||
      trans.get_streaming_width() < 4) {
    trans.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  const bool in_map = addr < uint64_t(kRegWords) * 4 && find_register(uint32_t(addr));
  const bool in_window =
      addr == kCounterCount ||
      (addr >= kCounterWindow && addr < kCounterWindow + 8 * counter_values_.size());
  if (!in_map && !in_window) {
    trans.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  uint32_t word = 0;
  if (trans.is_read()) {
    word = read_reg(uint32_t(addr));
    std::memcpy(trans.get_data_ptr(), &word, 4);
  } else if (trans.is_write()) {
    std::memcpy(&word, trans.get_data_ptr(), 4);
    if (in_window || !write_reg(uint32_t(addr), word)) {
      trans.set_response_status(tlm::TLM_COMMAND_ERROR_RESPONSE);
      return;
    }
  }
  delay += sc_core::sc_time(1e3 / cfg_.clock_mhz, sc_core::SC_NS);  // one bus cycle
  trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

void Accelerator::b_transport_mem(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  const uint64_t addr = trans.get_address();
  const uint64_t len = trans.get_data_length();
  if (trans.get_byte_enable_ptr() || trans.get_streaming_width() < len) {
    trans.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  if (addr > kMaxMemory || len > kMaxMemory - addr) {
    trans.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  if (trans.is_write()) {
    if (addr + len > mem_.size()) {
      // The backing store grows to what the driver maps; never under a running frame, whose
      // memory views would move.
      if (busy_) {
        trans.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
        return;
      }
      mem_.resize(addr + len, 0);
    }
    std::memcpy(mem_.data() + addr, trans.get_data_ptr(), len);
  } else if (trans.is_read()) {
    if (addr + len > mem_.size()) {
      trans.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
      return;
    }
    std::memcpy(trans.get_data_ptr(), mem_.data() + addr, len);
  }
  const uint64_t beats = (len + 7) / 8;
  dma_cycles_ += beats;
  delay += sc_core::sc_time(double(beats) * 1e3 / cfg_.clock_mhz, sc_core::SC_NS);
  trans.set_response_status(tlm::TLM_OK_RESPONSE);
}

bool Accelerator::decode(FrameSetup& s) {
  auto fail = [&](const std::string& why) {
    error_ = why;
    return false;
  };
  try {
    s.regs = dp::frame_regs_from_registers([&](uint32_t off) { return regs_[off / 4]; });
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  }
  const dp::FrameRegs& g = s.regs;
  if (g.img_w < 1 || g.img_h < 1 || g.img_w > hw::kMaxImageDim || g.img_h > hw::kMaxImageDim) {
    return fail("IMG_SIZE outside [1, " + std::to_string(hw::kMaxImageDim) + "]");
  }
  for (int a = 0; a < 3; ++a) {
    if (g.dims[a] < 1 || g.dims[a] > hw::kMaxDim) return fail("VOL_DIM outside [1, max_dim]");
  }
  const bool leap = g.flags.leap != dp::LeapMode::kPure;
  if (leap && !cfg_.skip_unit) return fail("FLAGS.LEAP set on a device without a skip unit");
  const uint64_t bank_bytes = uint64_t(dp::bank_words(g.dims)) * 2;
  const uint64_t stride = regs_[r::BANK_STRIDE / 4];
  if (stride < bank_bytes || stride % 2 != 0) return fail("BANK_STRIDE smaller than a bank or odd");
  auto inside = [&](uint64_t base, uint64_t bytes) { return base + bytes <= mem_.size(); };
  auto banks = [&](uint32_t base_reg, const char* what,
                   std::array<std::span<const uint16_t>, 8>& out) {
    const uint64_t base = regs_[base_reg / 4];
    if (base % 2 != 0 || !inside(base, 7 * stride + bank_bytes)) {
      error_ = std::string(what) + " banks outside device memory or misaligned";
      return false;
    }
    for (int b = 0; b < 8; ++b) {
      const auto* p = reinterpret_cast<const uint16_t*>(mem_.data() + base + uint64_t(b) * stride);
      out[b] = std::span<const uint16_t>(p, bank_bytes / 2);
    }
    return true;
  };
  const uint64_t fb = regs_[r::FB_BASE / 4];
  const uint64_t fb_bytes = uint64_t(g.img_w) * g.img_h * 4;
  if (fb % 4 != 0) return fail("FB_BASE misaligned");
  if (!inside(fb, fb_bytes)) mem_.resize(fb + fb_bytes, 0);
  if (!banks(r::VOX_BASE, "voxel", s.mem.voxel_banks)) return false;
  if (leap && !banks(r::DS_BASE, "distance", s.mem.ds_banks)) return false;
  const uint64_t lut = regs_[r::LUT_BASE / 4];
  if (lut % 8 != 0 || !inside(lut, kLutBytes))
    return fail("LUT outside device memory or misaligned");
  s.mem.lut = std::span<const uint64_t>(reinterpret_cast<const uint64_t*>(mem_.data() + lut),
                                        kLutBytes / 8);
  if (g.flags.shading == dp::ShadeMode::kPhong) {
    const uint64_t spec = regs_[r::SPEC_BASE / 4];
    if (spec % 4 != 0 || !inside(spec, kSpecBytes)) {
      return fail("specular LUT outside device memory or misaligned");
    }
    s.mem.spec_lut = std::span<const uint32_t>(
        reinterpret_cast<const uint32_t*>(mem_.data() + spec), kSpecBytes / 4);
  }
  s.framebuffer = mem_.data() + fb;
  s.units = units_;
  s.sim = cfg_;
  return true;
}

void Accelerator::publish_counters() {
  const FrameCounters& c = counters_;
  auto put64 = [&](uint32_t lo, uint64_t v) {
    regs_[lo / 4] = uint32_t(v);
    regs_[lo / 4 + 1] = uint32_t(v >> 32);
  };
  regs_[r::CNT_RAYS / 4] = uint32_t(c.rays);
  regs_[r::CNT_RAYS_HIT / 4] = uint32_t(c.rays_hit);
  regs_[r::CNT_TERMINATED / 4] = uint32_t(c.terminated);
  put64(r::CNT_ITER_LO, c.iterations);
  put64(r::CNT_SAMPLES_LO, c.samples);
  put64(r::CNT_SHADED_LO, c.shaded);
  put64(r::CNT_LEAPS_LO, c.leaps);
  put64(r::CNT_HIT_STEPS_LO, c.hit_steps);
  put64(r::CNT_CYCLES_LO, c.cycles);
  const auto list = counter_list(c);
  for (size_t k = 0; k < list.size(); ++k) counter_values_[k] = list[k].second;
}

void Accelerator::update_signals(const FrameEngine* run) {
  busy_sig_.write(busy_);
  for (int p = 0; p < kMaxPipelines; ++p) {
    const bool on = run && p < run->pipelines();
    in_flight_sig_[p].write(on ? uint32_t(run->pipeline(p).rays_in_flight()) : 0u);
    rays_done_sig_[p].write(on ? uint32_t(run->pipeline(p).rays_done()) : 0u);
  }
  if (run) cycle_sig_.write(run->now());
}

void Accelerator::run_frame() {
  busy_ = true;
  abort_ = false;
  error_.clear();
  regs_[r::STATUS / 4] = r::STATUS_BUSY_MASK;
  counters_ = FrameCounters{};
  FrameSetup setup;
  if (decode(setup)) {
    FrameEngine run(setup, counters_);
    uint64_t activations = 1;
    update_signals(&run);
    while (!run.done() && !abort_) {
      const uint64_t n = run.advance(uint64_t(cfg_.quantum));
      update_signals(&run);
      wait(int(n));
      ++activations;
    }
    run.finish();
    counters_.activations = activations;
    regs_[r::STATUS / 4] = abort_ ? 0u : r::STATUS_DONE_MASK;
  } else {
    regs_[r::STATUS / 4] = r::STATUS_DONE_MASK | r::STATUS_ERROR_MASK;
  }
  busy_ = false;
  if (!abort_) {
    regs_[r::IRQ_STATUS / 4] |= r::IRQ_STATUS_FRAME_DONE_MASK;
    publish_counters();
  }
  abort_ = false;
  update_signals(nullptr);
  irq.write(irq_pending());
}

void Accelerator::engine() {
  irq.write(false);
  update_signals(nullptr);
  for (;;) {
    wait();
    irq.write(irq_pending());
    if (!start_pending_) continue;
    start_pending_ = false;
    run_frame();
  }
}

void Accelerator::trace(sc_core::sc_trace_file* tf) const {
  sc_core::sc_trace(tf, busy_sig_, std::string(name()) + ".busy");
  sc_core::sc_trace(tf, cycle_sig_, std::string(name()) + ".cycle");
  sc_core::sc_trace(tf, irq, std::string(name()) + ".irq");
  for (int p = 0; p < cfg_.pipelines; ++p) {
    const std::string n = std::string(name()) + ".pipe" + std::to_string(p);
    sc_core::sc_trace(tf, in_flight_sig_[p], n + ".rays_in_flight");
    sc_core::sc_trace(tf, rays_done_sig_[p], n + ".rays_done");
  }
}

}  // namespace leapcast::sc
