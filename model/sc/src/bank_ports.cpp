#include "leapcast/sc/bank_ports.hpp"

#include <algorithm>

namespace leapcast::sc {

BankPorts::BankPorts(int banks, int ports) : banks_(banks), ports_(ports) {
  new_cycle();
}

int BankPorts::serve(Need& need) {
  int granted = 0;
  for (int b = 0; b < banks_; ++b) {
    const int g = std::min<int>(need[b], budget_[b]);
    need[b] = uint8_t(need[b] - g);
    budget_[b] -= g;
    granted += g;
  }
  return granted;
}

BankPorts::Need BankPorts::cell(const std::array<bool, 8>& bank_valid) const {
  Need n{};
  for (int b = 0; b < 8; ++b) {
    if (bank_valid[b]) ++n[b % banks_];
  }
  return n;
}

BankPorts::Need BankPorts::words(const std::array<uint8_t, 8>& words) const {
  Need n{};
  for (int b = 0; b < 8; ++b) n[b % banks_] = uint8_t(n[b % banks_] + words[b]);
  return n;
}

BankPorts::Need BankPorts::word(uint8_t bank) const {
  Need n{};
  n[bank % banks_] = 1;
  return n;
}

bool BankPorts::complete(const Need& need) {
  return std::all_of(need.begin(), need.end(), [](uint8_t v) { return v == 0; });
}

}  // namespace leapcast::sc
