// The read ports of a banked memory (voxel or distance), shared by every pipeline. Each cycle a
// physical bank serves at most `ports` reads; a request that cannot get all its reads keeps the
// rest for the next cycle, so bank conflicts and port contention show up as stall cycles.
#pragma once

#include <array>
#include <cstdint>

namespace leapcast::sc {

class BankPorts {
 public:
  using Need = std::array<uint8_t, 8>;  // outstanding reads per physical bank

  BankPorts(int banks, int ports);
  void new_cycle() { budget_.fill(ports_); }
  // Grants what this cycle's budget allows; returns how many reads were granted. The request is
  // complete when every entry of `need` is 0.
  int serve(Need& need);
  // The reads of a 2x2x2 fetch: one per valid logical bank (dp::AddressOut::bank_valid).
  Need cell(const std::array<bool, 8>& bank_valid) const;
  // `words[b]` reads of logical bank b.
  Need words(const std::array<uint8_t, 8>& words) const;
  // The read of one word in logical bank `bank`.
  Need word(uint8_t bank) const;
  static bool complete(const Need& need);
  int ports() const { return ports_; }

 private:
  int banks_;
  int ports_;
  std::array<int, 8> budget_{};
};

}  // namespace leapcast::sc
