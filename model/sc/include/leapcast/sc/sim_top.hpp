// The elaborated simulation: clock, accelerator, and the host side of its buses (a TLM-2.0
// initiator for registers and one for DMA, and an interrupt line). SystemC allows one
// elaboration per process, so a process builds one SimTop and feeds it frame after frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "leapcast/sc/accelerator.hpp"
#include "leapcast/sc/sim_config.hpp"
#include "leapcast/sc/units.hpp"

namespace leapcast::sc {

class SimTop {
 public:
  // Elaborates the model (the clock period comes from cfg.clock_mhz and stays fixed; later
  // configure() calls change only the modelled time). A non-empty vcd_path records the key
  // per-pipeline signals and forces a one-cycle quantum. Throws std::logic_error if a SimTop
  // already exists in this process.
  explicit SimTop(const SimConfig& cfg, const std::string& vcd_path = {});
  ~SimTop();
  SimTop(const SimTop&) = delete;
  SimTop& operator=(const SimTop&) = delete;

  Accelerator& device();
  bool tracing() const;

  // Host bus transactions. Throw std::runtime_error on an error response.
  void write_reg(uint32_t offset, uint32_t value);
  uint32_t read_reg(uint32_t offset);
  void mem_write(uint64_t addr, const void* data, size_t bytes);
  void mem_read(uint64_t addr, void* data, size_t bytes);
  // Runs the simulation until the interrupt is pending or `timeout_s` of simulated time pass.
  bool run_until_irq(double timeout_s);

  // The plain C++ units, owned here, for frames that use them.
  DatapathUnits& cpp_units();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace leapcast::sc
