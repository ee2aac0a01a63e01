#include "leapcast/sc/sim_top.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>

// libsystemc defines main(), which calls sc_main(). Every leapcast program brings its own main();
// if one does not (a test that lost gtest_main to SystemC's main), this says so and fails
// instead of exiting 0 without running anything. Weak, so a program can define its own.
extern "C" __attribute__((weak)) int sc_main(int, char*[]) {
  std::fputs("leapcast: SystemC's main() ran instead of the program's own main()\n", stderr);
  return 1;
}

namespace leapcast::sc {

namespace {

bool g_exists = false;

// The host end of the device's buses: what a PCIe bridge or an SoC interconnect would be.
class HostBus : public sc_core::sc_module {
 public:
  tlm_utils::simple_initiator_socket<HostBus> reg_init;
  tlm_utils::simple_initiator_socket<HostBus> dma_init;
  sc_core::sc_in<bool> irq_in;

  explicit HostBus(sc_core::sc_module_name name)
      : sc_core::sc_module(name), reg_init("reg_init"), dma_init("dma_init"), irq_in("irq_in") {
    SC_HAS_PROCESS(HostBus);
    SC_METHOD(on_irq);
    sensitive << irq_in.pos();
    dont_initialize();
  }

 private:
  // The host wakes up: hand control back to whoever is waiting in run_until_irq.
  void on_irq() { sc_core::sc_pause(); }
};

}  // namespace

struct SimTop::Impl {
  std::unique_ptr<DatapathUnits> cpp;
  sc_core::sc_clock clock;
  sc_core::sc_signal<bool> irq;
  Accelerator acc;
  HostBus host;
  sc_core::sc_trace_file* vcd = nullptr;

  Impl(const SimConfig& cfg, std::unique_ptr<DatapathUnits> units)
      : cpp(std::move(units)),
        clock("clk", sc_core::sc_time(1e3 / cfg.clock_mhz, sc_core::SC_NS)),
        irq("irq"),
        acc("accelerator", cfg, cpp.get()),
        host("host") {
    acc.clk(clock);
    acc.irq(irq);
    host.irq_in(irq);
    host.reg_init.bind(acc.reg_socket);
    host.dma_init.bind(acc.mem_socket);
  }

  void transport(tlm_utils::simple_initiator_socket<HostBus>& sock, tlm::tlm_command cmd,
                 uint64_t addr, void* data, size_t bytes, const char* what) {
    tlm::tlm_generic_payload t;
    t.set_command(cmd);
    t.set_address(addr);
    t.set_data_ptr(static_cast<unsigned char*>(data));
    t.set_data_length(unsigned(bytes));
    t.set_streaming_width(unsigned(bytes));
    t.set_byte_enable_ptr(nullptr);
    t.set_dmi_allowed(false);
    t.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    sock->b_transport(t, delay);
    if (t.is_response_error()) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s at 0x%llx failed: %s", what,
                    static_cast<unsigned long long>(addr), t.get_response_string().c_str());
      throw std::runtime_error(buf);
    }
  }
};

SimTop::SimTop(const SimConfig& cfg_in, const std::string& vcd_path) {
  if (g_exists) throw std::logic_error("one SimTop per process (SystemC elaborates once)");
  SimConfig cfg = cfg_in;
  if (!vcd_path.empty()) cfg.quantum = 1;
  cfg.validate();
  impl_ = std::make_unique<Impl>(cfg, make_cpp_units());
  g_exists = true;
  if (!vcd_path.empty()) {
    std::string base = vcd_path;
    if (base.size() > 4 && base.substr(base.size() - 4) == ".vcd") base.resize(base.size() - 4);
    impl_->vcd = sc_core::sc_create_vcd_trace_file(base.c_str());
    impl_->acc.trace(impl_->vcd);
  }
  // Finish elaboration now so that the sockets are bound before the first register access.
  sc_core::sc_start(sc_core::SC_ZERO_TIME);
}

SimTop::~SimTop() {
  if (impl_ && impl_->vcd) sc_core::sc_close_vcd_trace_file(impl_->vcd);
}

Accelerator& SimTop::device() {
  return impl_->acc;
}
bool SimTop::tracing() const {
  return impl_->vcd != nullptr;
}
DatapathUnits& SimTop::cpp_units() {
  return *impl_->cpp;
}

void SimTop::write_reg(uint32_t offset, uint32_t value) {
  impl_->transport(impl_->host.reg_init, tlm::TLM_WRITE_COMMAND, offset, &value, 4,
                   "register write");
}

uint32_t SimTop::read_reg(uint32_t offset) {
  uint32_t v = 0;
  impl_->transport(impl_->host.reg_init, tlm::TLM_READ_COMMAND, offset, &v, 4, "register read");
  return v;
}

void SimTop::mem_write(uint64_t addr, const void* data, size_t bytes) {
  constexpr size_t kBurst = size_t(1) << 20;
  auto* p = static_cast<unsigned char*>(const_cast<void*>(data));
  // The first burst reaches the end of the region so that the backing store grows once.
  if (bytes > kBurst) {
    const size_t tail = std::min(kBurst, bytes);
    impl_->transport(impl_->host.dma_init, tlm::TLM_WRITE_COMMAND, addr + bytes - tail,
                     p + bytes - tail, tail, "DMA write");
    bytes -= tail;
  }
  for (size_t off = 0; off < bytes; off += kBurst) {
    const size_t n = std::min(kBurst, bytes - off);
    impl_->transport(impl_->host.dma_init, tlm::TLM_WRITE_COMMAND, addr + off, p + off, n,
                     "DMA write");
  }
}

void SimTop::mem_read(uint64_t addr, void* data, size_t bytes) {
  constexpr size_t kBurst = size_t(1) << 20;
  auto* p = static_cast<unsigned char*>(data);
  for (size_t off = 0; off < bytes; off += kBurst) {
    const size_t n = std::min(kBurst, bytes - off);
    impl_->transport(impl_->host.dma_init, tlm::TLM_READ_COMMAND, addr + off, p + off, n,
                     "DMA read");
  }
}

bool SimTop::run_until_irq(double timeout_s) {
  if (impl_->acc.irq_pending()) return true;
  sc_core::sc_start(sc_core::sc_time(timeout_s, sc_core::SC_SEC));
  return impl_->acc.irq_pending();
}

}  // namespace leapcast::sc
