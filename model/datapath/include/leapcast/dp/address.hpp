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

// Reorders the 8 bank words into corners c = dx | dy<<1 | dz<<2; invalid banks read 0.
std::array<uint16_t, 8> gather_corners(const AddressOut& addr,
                                       const std::array<uint16_t, 8>& bank_data);

// The position one voxel away along `axis` (0..2), `sign` +1 or -1 (central gradient).
Vec3i32 neighbour_position(const Vec3i32& pos, int axis, int sign, const DatapathConfig& cfg);

}  // namespace leapcast::dp
