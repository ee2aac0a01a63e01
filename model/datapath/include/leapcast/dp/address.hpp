// Sample addressing and the banked memory layout shared by the voxel and distance memories.
//
// Voxel (x, y, z) lives in bank b = (x&1) | (y&1)<<1 | (z&1)<<2 at word
// (x>>1) + hx*((y>>1) + hy*(z>>1)) with hx = (nx+1)>>1, hy = (ny+1)>>1, so the 8 corners of any
// cell are in 8 different banks and are fetched in one access each.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"

namespace leapcast::dp {

// Words per bank for a volume of `dims` (hx * hy * hz).
uint32_t bank_words(const Vec3i32& dims);
uint8_t bank_of(int32_t x, int32_t y, int32_t z);
uint32_t bank_address(int32_t x, int32_t y, int32_t z, const Vec3i32& dims);
// Splits an x-fastest linear array into the 8 banks (padding words are 0).
std::array<std::vector<uint16_t>, 8> split_banks(std::span<const uint16_t> linear,
                                                 const Vec3i32& dims);

struct AddressIn {
  Vec3i32 pos{0, 0, 0};  // Q.F
  Vec3i32 dims{0, 0, 0};
};
struct AddressOut {
  Vec3i32 base{0, 0, 0};                // floor(pos): corner (0,0,0) of the cell, in [-1, n-1]
  std::array<uint16_t, 3> w{0, 0, 0};   // weights: top W bits of the position fraction
  uint8_t parity = 0;                   // bank_of(base); bank b serves corner b ^ parity
  std::array<uint32_t, 8> bank_addr{};  // word address per bank
  std::array<bool, 8> bank_valid{};     // false: corner outside the volume, the bank reads 0
};
AddressOut sample_address(const AddressIn& in, const DatapathConfig& cfg);

// The part of sample_address that does not depend on the memory layout: the cell base
// floor(pos) and the weights. sample_address uses it, and so do software readers of a linear
// copy of the memory (PaddedGrid), so both see the same cell.
struct CellPos {
  Vec3i32 base{0, 0, 0};
  std::array<uint16_t, 3> w{0, 0, 0};
};
[[gnu::always_inline]] inline CellPos cell_of(const Vec3i32& pos, const DatapathConfig& cfg) {
  CellPos c;
  const int f = cfg.pos_frac_bits;
  const uint32_t frac_mask = (uint32_t(1) << f) - 1;
  for (int a = 0; a < 3; ++a) {
    c.base[a] = pos[a] >> f;  // floor: arithmetic shift (C++20)
    c.w[a] = uint16_t((uint32_t(pos[a]) & frac_mask) >> (f - cfg.weight_bits));
  }
  return c;
}

// A banked memory copied into one x-fastest array with a zero border of kPad voxels, for
// software readers: the words of the 8 banks, read with one index per cell instead of 8 bank
// addresses. Voxels outside the volume read 0 exactly as invalid banks do.
struct PaddedGrid {
  static constexpr int kPad = 2;
  Vec3i32 dims{0, 0, 0};
  int64_t sy = 0, sz = 0;  // strides of y and z in words (x is 1)
  std::vector<uint16_t> words;
  bool empty() const { return words.empty(); }
  // Whether the cell at `base` (corners base .. base + 1) lies inside the padded array.
  bool holds_cell(const Vec3i32& base) const {
    for (int a = 0; a < 3; ++a) {
      if (base[a] < -kPad || base[a] + 1 >= dims[a] + kPad) return false;
    }
    return true;
  }
  const uint16_t* at(const Vec3i32& v) const {
    return words.data() + (int64_t(v[0]) + kPad) + (int64_t(v[1]) + kPad) * sy +
           (int64_t(v[2]) + kPad) * sz;
  }
};
PaddedGrid pad_banks(const std::array<std::span<const uint16_t>, 8>& banks, const Vec3i32& dims);

// Reorders the 8 bank words into corners c = dx | dy<<1 | dz<<2; invalid banks read 0.
std::array<uint16_t, 8> gather_corners(const AddressOut& addr,
                                       const std::array<uint16_t, 8>& bank_data);

// The position one voxel away along `axis` (0..2), `sign` +1 or -1 (central gradient).
Vec3i32 neighbour_position(const Vec3i32& pos, int axis, int sign, const DatapathConfig& cfg);

}  // namespace leapcast::dp
