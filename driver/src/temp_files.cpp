#include "leapcast/temp_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace leapcast {

namespace {

// A signal handler may only call async-signal-safe functions, so the names live in fixed
// buffers claimed with atomics.
constexpr int kSlots = 64;
constexpr size_t kSlotPath = 4096;
char g_slot_path[kSlots][kSlotPath];
std::atomic<int> g_slot_state[kSlots];  // 0 free, 1 being filled, 2 live

struct sigaction g_previous_int, g_previous_term;

extern "C" void remove_temps_and_reraise(int sig) {
  remove_live_temps();
  // Hand the signal to whoever had it before us, or die of it as if we had never been here.
  const struct sigaction& prev = sig == SIGINT ? g_previous_int : g_previous_term;
  if (!(prev.sa_flags & SA_SIGINFO) && prev.sa_handler != SIG_DFL && prev.sa_handler != SIG_IGN) {
    prev.sa_handler(sig);
    return;
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction& prev = sig == SIGINT ? g_previous_int : g_previous_term;
      if (::sigaction(sig, nullptr, &prev) != 0) continue;
      // An ignored signal (nohup, a background job) stays ignored.
      if (!(prev.sa_flags & SA_SIGINFO) && prev.sa_handler == SIG_IGN) continue;
      struct sigaction act {};
      act.sa_handler = remove_temps_and_reraise;
      sigemptyset(&act.sa_mask);
      act.sa_flags = SA_RESTART;
      ::sigaction(sig, &act, nullptr);
    }
  });
}

}  // namespace

int register_temp(const std::string& path) {
  install_handlers_once();
  if (path.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slot_state[i].compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
      std::memcpy(g_slot_path[i], path.c_str(), path.size() + 1);
      g_slot_state[i].store(2, std::memory_order_release);
      return i;
    }
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0) g_slot_state[slot].store(0, std::memory_order_release);
}

void remove_live_temps() noexcept {
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_state[i].load(std::memory_order_acquire) == 2) ::unlink(g_slot_path[i]);
  }
}

}  // namespace leapcast
