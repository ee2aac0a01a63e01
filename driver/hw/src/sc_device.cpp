#include "leapcast/hwdriver/sc_device.hpp"

#include <memory>
#include <stdexcept>
#include <utility>

#include <systemc>

#include "leapcast/sc/rtl_units.hpp"
#include "leapcast/sc/sim_top.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::hwdriver {

namespace {

// The process's one simulation and the driver-side bookkeeping that goes with it.
struct Platform {
  std::unique_ptr<sc::SimTop> sim;
  std::unique_ptr<sc::DatapathUnits> rtl;
  std::string trace_path;
  std::map<std::string, std::string> resident;
  uint64_t dma_bytes = 0;

  // The Verilated models are not destroyed at exit: their context is a static of the Verilator
  // runtime that may already be gone then, and tearing them down would deadlock on its mutex.
  ~Platform() { static_cast<void>(rtl.release()); }
};

Platform& platform() {
  static Platform p;
  return p;
}

sc::SimTop& sim() {
  Platform& p = platform();
  if (!p.sim) throw std::logic_error("ScDevice: no simulation");
  return *p.sim;
}

template <typename F>
auto bus(F&& f) {
  try {
    return f();
  } catch (const std::runtime_error& e) {
    throw DeviceError(e.what());
  }
}

}  // namespace

ScDevice::ScDevice(std::string backend, const sc::SimConfig& cfg, const std::string& trace_path)
    : backend_(std::move(backend)) {
  Platform& p = platform();
  if (!p.sim) {
    try {
      cfg.validate();
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    p.sim = std::make_unique<sc::SimTop>(cfg, trace_path);
    p.trace_path = trace_path;
  } else if (!trace_path.empty() && trace_path != p.trace_path) {
    fail("trace '" + trace_path +
         "' must be requested by the first hardware renderer of the process (the simulation is "
         "elaborated once)");
  }
}

void ScDevice::fail(const std::string& message) const {
  throw InputError(backend_ + ": " + message);
}

void ScDevice::write_reg(uint32_t offset, uint32_t value) {
  bus([&] {
    sim().write_reg(offset, value);
    return 0;
  });
}

uint32_t ScDevice::read_reg(uint32_t offset) {
  return bus([&] { return sim().read_reg(offset); });
}

void ScDevice::dma_write(uint64_t device_addr, std::span<const std::byte> host) {
  bus([&] {
    sim().mem_write(device_addr, host.data(), host.size());
    return 0;
  });
  platform().dma_bytes += host.size();
}

void ScDevice::dma_read(uint64_t device_addr, std::span<std::byte> host) {
  bus([&] {
    sim().mem_read(device_addr, host.data(), host.size());
    return 0;
  });
  platform().dma_bytes += host.size();
}

bool ScDevice::wait_irq(std::chrono::nanoseconds timeout) {
  return sim().run_until_irq(double(timeout.count()) * 1e-9);
}

void ScDevice::configure(const sc::SimConfig& cfg) {
  sc::SimConfig c = cfg;
  if (sim().tracing()) c.quantum = 1;
  try {
    sim().device().configure(c);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
}

void ScDevice::select_units(sc::UnitImpl impl) {
  Platform& p = platform();
  if (impl == sc::UnitImpl::kCpp) {
    sim().device().set_units(&sim().cpp_units());
    return;
  }
  if (!p.rtl) {
    if (!sc::rtl_units_available()) {
      fail("this build has no Verilated datapath units");
    }
    p.rtl = sc::make_rtl_units();
  }
  sim().device().set_units(p.rtl.get());
}

std::string ScDevice::resident(const std::string& region) const {
  const auto& r = platform().resident;
  const auto it = r.find(region);
  return it == r.end() ? std::string() : it->second;
}

void ScDevice::set_resident(const std::string& region, const std::string& tag) {
  platform().resident[region] = tag;
}

uint64_t ScDevice::dma_bytes() const {
  return platform().dma_bytes;
}
uint64_t ScDevice::delta_cycles() const {
  return sc_core::sc_delta_count();
}

}  // namespace leapcast::hwdriver
