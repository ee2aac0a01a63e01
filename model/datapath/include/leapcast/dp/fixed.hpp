// Integer helpers every unit shares. All are total (no undefined behaviour for any input the
// units pass them) and describe operations a hardware block performs the same way.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace leapcast::dp {

// floor(a / b) and ceil(a / b) for b > 0.
constexpr int64_t floor_div(int64_t a, int64_t b) {
  const int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
constexpr int64_t ceil_div(int64_t a, int64_t b) {
  const int64_t q = a / b;
  return (a % b != 0 && a > 0) ? q + 1 : q;
}
// a / b rounded to nearest, halves away from zero, for b > 0 (symmetric in the sign of a).
constexpr int64_t div_round(int64_t a, int64_t b) {
  const uint64_t m = a < 0 ? uint64_t(0) - uint64_t(a) : uint64_t(a);
  const uint64_t q = (m + uint64_t(b) / 2) / uint64_t(b);
  return a < 0 ? -int64_t(q) : int64_t(q);
}
// x / 2^s rounded to nearest, halves up (s in [1, 62], x >= 0).
constexpr uint64_t round_shift(uint64_t x, int s) {
  return (x + (uint64_t(1) << (s - 1))) >> s;
}
// x / 2^s truncated toward zero (symmetric in the sign of x), s in [0, 62].
constexpr int64_t trunc_shift(int64_t x, int s) {
  return x < 0 ? -int64_t((uint64_t(0) - uint64_t(x)) >> s) : int64_t(uint64_t(x) >> s);
}
// floor(x / 2^s) for signed x, s in [0, 62]: an arithmetic shift right (defined in C++20).
constexpr int64_t floor_shift(int64_t x, int s) {
  return x >> s;
}

// floor(sqrt(x)) by the bit-serial restoring square root the RTL's leapcast_isqrt implements.
constexpr uint64_t isqrt64_bitserial(uint64_t x) {
  uint64_t root = 0;
  uint64_t bit = uint64_t(1) << 62;
  while (bit > x) bit >>= 2;
  while (bit != 0) {
    if (x >= root + bit) {
      x -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}

// floor(sqrt(x)), exact for every 64-bit x: the same function as isqrt64_bitserial, computed
// at run time from the double square root (within a few units) and corrected in 128 bits.
constexpr uint64_t isqrt64(uint64_t x) {
  if (std::is_constant_evaluated()) return isqrt64_bitserial(x);
  uint64_t r = uint64_t(std::sqrt(double(x)));
  while (static_cast<unsigned __int128>(r) * r > x) --r;
  while (static_cast<unsigned __int128>(r + 1) * (r + 1) <= x) ++r;
  return r;
}

// Widens an unsigned from_bits-bit value to to_bits by repeating its bit pattern, so 0 maps to 0
// and full scale (all ones) maps to full scale. from_bits, to_bits in [1, 32].
constexpr uint32_t replicate_bits(uint32_t x, int from_bits, int to_bits) {
  if (from_bits >= to_bits) return x >> (from_bits - to_bits);
  uint64_t out = 0;
  int filled = 0;
  while (filled < to_bits) {
    out = (out << from_bits) | x;
    filled += from_bits;
  }
  return uint32_t(out >> (filled - to_bits));
}

}  // namespace leapcast::dp
