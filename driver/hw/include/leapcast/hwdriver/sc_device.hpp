// The Device contract implemented over the SystemC model of model/sc. The process has one
// elaborated simulation (SystemC elaborates once); every ScDevice is a handle to it, so the
// `systemc` and `rtl` renderers of a process share the device and take turns between frames.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "leapcast/hwdriver/device.hpp"
#include "leapcast/sc/sim_config.hpp"

namespace leapcast::hwdriver {

class ScDevice final : public Device {
 public:
  // Elaborates the simulation on first use with `cfg` (its clock_mhz fixes the simulated clock
  // period) and a VCD trace when `trace_path` is set. Later handles reuse it; asking a later
  // handle for a different trace throws InputError (the trace file is fixed at elaboration).
  // `backend` ("systemc" or "rtl") names the handle's renderer in its configuration errors, in
  // the backend parameters' format "<backend>: <message>" (params.hpp).
  ScDevice(std::string backend, const sc::SimConfig& cfg, const std::string& trace_path);

  void write_reg(uint32_t offset, uint32_t value) override;
  uint32_t read_reg(uint32_t offset) override;
  void dma_write(uint64_t device_addr, std::span<const std::byte> host) override;
  void dma_read(uint64_t device_addr, std::span<std::byte> host) override;
  bool wait_irq(std::chrono::nanoseconds timeout) override;

  // Simulation-side knobs (no registers on a real device): the modelled hardware and which
  // implementation the datapath stages call. Applied between frames.
  void configure(const sc::SimConfig& cfg);
  void select_units(sc::UnitImpl impl);

  // What the driver last DMA'd into a device region, so a renderer re-sends a memory image only
  // when it (or another renderer sharing the device) changed it.
  std::string resident(const std::string& region) const;
  void set_resident(const std::string& region, const std::string& tag);

  uint64_t dma_bytes() const;
  uint64_t delta_cycles() const;

 private:
  [[noreturn]] void fail(const std::string& message) const;

  std::string backend_;
};

}  // namespace leapcast::hwdriver
