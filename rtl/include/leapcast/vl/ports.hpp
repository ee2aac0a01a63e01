// Field access on Verilated packed ports (CData/SData/IData/QData or VlWide<N>), shared by the
// model's RTL bridge (model/rtl_bridge) and the unit test benches (rtl/test/harness.hpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>

namespace leapcast::vl {

template <class P>
void put(P& port, unsigned lsb, unsigned width, uint64_t v) {
  if constexpr (std::is_integral_v<P>) {
    const uint64_t mask = width >= 64 ? ~uint64_t(0) : (uint64_t(1) << width) - 1;
    port = P((uint64_t(port) & ~(mask << lsb)) | ((v & mask) << lsb));
  } else {
    while (width > 0) {
      const unsigned w = lsb / 32, off = lsb % 32;
      const unsigned n = std::min(width, 32 - off);
      const uint32_t mask = n == 32 ? ~uint32_t(0) : ((uint32_t(1) << n) - 1);
      port[w] = (port[w] & ~(mask << off)) | ((uint32_t(v) & mask) << off);
      v >>= n;
      lsb += n;
      width -= n;
    }
  }
}

template <class P>
uint64_t get(const P& port, unsigned lsb, unsigned width) {
  if constexpr (std::is_integral_v<P>) {
    const uint64_t mask = width >= 64 ? ~uint64_t(0) : (uint64_t(1) << width) - 1;
    return (uint64_t(port) >> lsb) & mask;
  } else {
    uint64_t v = 0;
    unsigned done = 0;
    while (done < width) {
      const unsigned w = lsb / 32, off = lsb % 32;
      const unsigned n = std::min(width - done, 32 - off);
      const uint32_t mask = n == 32 ? ~uint32_t(0) : ((uint32_t(1) << n) - 1);
      v |= uint64_t((port[w] >> off) & mask) << done;
      done += n;
      lsb += n;
    }
    return v;
  }
}

// Element i of a packed array of `width`-bit elements.
template <class P>
void put_el(P& port, unsigned i, unsigned width, uint64_t v) {
  put(port, i * width, width, v);
}
template <class P>
uint64_t get_el(const P& port, unsigned i, unsigned width) {
  return get(port, i * width, width);
}

inline int64_t sign_extend(uint64_t v, unsigned width) {
  const uint64_t m = uint64_t(1) << (width - 1);
  return int64_t((v ^ m) - m);
}

}  // namespace leapcast::vl
