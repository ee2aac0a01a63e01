// The accelerator as a SystemC module: the register file behind a TLM-2.0 target socket, the
// device memory behind a second target socket (the DMA path), the frame engine as one clocked
// process, and the frame-done interrupt.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

#include "leapcast/sc/counters.hpp"
#include "leapcast/sc/frame_engine.hpp"
#include "leapcast/sc/sim_config.hpp"
#include "leapcast/sc/units.hpp"

namespace leapcast::sc {

class Accelerator : public sc_core::sc_module {
 public:
  sc_core::sc_in<bool> clk;
  sc_core::sc_out<bool> irq;  // level: CTRL.IRQ_EN && IRQ_STATUS.FRAME_DONE
  // Register file: 32-bit accesses at the offsets of leapcast::hw::reg, plus the counter window
  // (counters.hpp). Unknown offsets answer TLM_ADDRESS_ERROR_RESPONSE.
  tlm_utils::simple_target_socket<Accelerator> reg_socket;
  // Device memory, byte addressed. Bursts of any length; each annotates one cycle per 8 bytes
  // (a 64-bit DMA bus), accumulated in dma_cycles().
  tlm_utils::simple_target_socket<Accelerator> mem_socket;

  Accelerator(sc_core::sc_module_name name, const SimConfig& cfg, DatapathUnits* units);

  // Simulation-side knobs, not registers: they change the modelled hardware between frames
  // without re-elaboration. Both throw std::logic_error while a frame runs.
  void configure(const SimConfig& cfg);
  void set_units(DatapathUnits* units);
  const SimConfig& config() const { return cfg_; }

  bool busy() const { return busy_; }
  bool irq_pending() const;
  const FrameCounters& last_counters() const { return counters_; }
  std::string last_error() const { return error_; }
  uint64_t dma_cycles() const { return dma_cycles_; }
  uint64_t memory_size() const { return mem_.size(); }
  // Adds the key per-pipeline signals to a VCD/FST trace file (before the first sc_start).
  void trace(sc_core::sc_trace_file* tf) const;

 private:
  void b_transport_reg(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  void b_transport_mem(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  uint32_t read_reg(uint32_t offset) const;
  bool write_reg(uint32_t offset, uint32_t value);
  void engine();
  void run_frame();
  // Decodes the frame registers and memory map; false (and error_) for a frame to reject.
  bool decode(FrameSetup& setup);
  void publish_counters();
  void update_signals(const FrameEngine* run);

  SimConfig cfg_;
  DatapathUnits* units_;
  std::vector<uint32_t> regs_;  // by offset / 4, the generated map's range
  std::vector<uint8_t> mem_;
  FrameCounters counters_;
  std::vector<uint64_t> counter_values_;
  std::string error_;
  bool start_pending_ = false;
  bool abort_ = false;
  bool busy_ = false;
  uint64_t dma_cycles_ = 0;

  sc_core::sc_signal<bool> busy_sig_;
  std::array<sc_core::sc_signal<uint32_t>, kMaxPipelines> in_flight_sig_;
  std::array<sc_core::sc_signal<uint32_t>, kMaxPipelines> rays_done_sig_;
  sc_core::sc_signal<uint64_t> cycle_sig_;
};

}  // namespace leapcast::sc
