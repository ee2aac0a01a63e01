// The contract between the leapcast driver and the accelerator: register access, DMA and the
// frame-done interrupt. The driver programs a frame only through these five calls, so the same
// driver code runs on the SystemC model (ScDevice), on the RTL-unit model and, behind a
// kernel/PCIe adapter, on a board.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace leapcast::hwdriver {

// A bus error from the device: unknown or read-only register, DMA outside device memory.
class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Device {
 public:
  virtual ~Device() = default;

  // Writes one 32-bit register at a byte offset of leapcast::hw::reg (rtl/config/leapcast_hw.json).
  // Implemented by the device's register file (the simulation adapter forwards it as a TLM-2.0
  // write to the model's register target); called by the driver to program and start frames.
  virtual void write_reg(uint32_t offset, uint32_t value) = 0;
  // Reads one 32-bit register (status, counters, the counter window). Implemented by the device
  // (adapter: TLM read); called by the driver after the interrupt.
  virtual uint32_t read_reg(uint32_t offset) = 0;
  // Copies a host buffer into device memory at `device_addr` (voxel and distance banks, LUTs).
  // Implemented by the device's DMA engine (adapter: TLM write bursts into the model's memory
  // target); called by the driver when a memory image changed. Returns when the copy is done.
  virtual void dma_write(uint64_t device_addr, std::span<const std::byte> host) = 0;
  // Copies device memory (the frame buffer) into a host buffer. Implemented by the DMA engine
  // (adapter: TLM read bursts); called by the driver after the frame-done interrupt.
  virtual void dma_read(uint64_t device_addr, std::span<std::byte> host) = 0;
  // Blocks until the device raises its interrupt (CTRL.IRQ_EN && IRQ_STATUS.FRAME_DONE) or the
  // timeout passes; returns whether the interrupt is pending. Implemented by the platform (the
  // adapter runs the simulation until the interrupt, so its timeout counts device time); called
  // by the driver after CTRL.START.
  virtual bool wait_irq(std::chrono::nanoseconds timeout) = 0;
};

}  // namespace leapcast::hwdriver
