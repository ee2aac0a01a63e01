#include "leapcast/dp/address.hpp"

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

uint32_t bank_words(const Vec3i32& dims) {
  return uint32_t((dims[0] + 1) >> 1) * uint32_t((dims[1] + 1) >> 1) * uint32_t((dims[2] + 1) >> 1);
}

uint8_t bank_of(int32_t x, int32_t y, int32_t z) {
  return uint8_t((x & 1) | ((y & 1) << 1) | ((z & 1) << 2));
}

uint32_t bank_address(int32_t x, int32_t y, int32_t z, const Vec3i32& dims) {
  const uint32_t hx = uint32_t(dims[0] + 1) >> 1;
  const uint32_t hy = uint32_t(dims[1] + 1) >> 1;
  return uint32_t(x >> 1) + hx * (uint32_t(y >> 1) + hy * uint32_t(z >> 1));
}

std::array<std::vector<uint16_t>, 8> split_banks(std::span<const uint16_t> linear,
                                                 const Vec3i32& dims) {
  std::array<std::vector<uint16_t>, 8> banks;
  for (auto& b : banks) b.assign(bank_words(dims), 0);
  size_t i = 0;
  for (int32_t z = 0; z < dims[2]; ++z) {
    for (int32_t y = 0; y < dims[1]; ++y) {
      for (int32_t x = 0; x < dims[0]; ++x, ++i) {
        banks[bank_of(x, y, z)][bank_address(x, y, z, dims)] = linear[i];
      }
    }
  }
  return banks;
}

PaddedGrid pad_banks(const std::array<std::span<const uint16_t>, 8>& banks, const Vec3i32& dims) {
  PaddedGrid g;
  g.dims = dims;
  const int64_t px = dims[0] + 2 * PaddedGrid::kPad, py = dims[1] + 2 * PaddedGrid::kPad;
  const int64_t pz = dims[2] + 2 * PaddedGrid::kPad;
  g.sy = px;
  g.sz = px * py;
  g.words.assign(size_t(px * py * pz), 0);
  for (int32_t z = 0; z < dims[2]; ++z) {
    for (int32_t y = 0; y < dims[1]; ++y) {
      const size_t row = size_t(g.at({0, y, z}) - g.words.data());
      for (int32_t x = 0; x < dims[0]; ++x) {
        g.words[row + size_t(x)] = banks[bank_of(x, y, z)][bank_address(x, y, z, dims)];
      }
    }
  }
  return g;
}

AddressOut sample_address(const AddressIn& in, const DatapathConfig& cfg) {
  AddressOut out;
  const CellPos cell = cell_of(in.pos, cfg);
  out.base = cell.base;
  out.w = cell.w;
  // Per axis, the half coordinate (word index) and validity of the low and high corner.
  std::array<std::array<uint32_t, 2>, 3> half{};
  std::array<std::array<bool, 2>, 3> ok{};
  for (int a = 0; a < 3; ++a) {
    const int32_t b = out.base[a];
    for (int d = 0; d < 2; ++d) {
      ok[a][d] = b + d >= 0 && b + d < in.dims[a];
      half[a][d] = uint32_t((b + d) >> 1);
    }
  }
  out.parity = bank_of(out.base[0], out.base[1], out.base[2]);
  const uint32_t hx = uint32_t(in.dims[0] + 1) >> 1;
  const uint32_t hy = uint32_t(in.dims[1] + 1) >> 1;
  for (uint8_t c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const uint8_t bank = c ^ out.parity;
    const bool valid = ok[0][dx] && ok[1][dy] && ok[2][dz];
    out.bank_valid[bank] = valid;
    out.bank_addr[bank] = valid ? half[0][dx] + hx * (half[1][dy] + hy * half[2][dz]) : 0;
  }
  return out;
}

std::array<uint16_t, 8> gather_corners(const AddressOut& addr,
                                       const std::array<uint16_t, 8>& bank_data) {
  std::array<uint16_t, 8> corners{};
  for (uint8_t c = 0; c < 8; ++c) {
    const uint8_t bank = c ^ addr.parity;
    corners[c] = addr.bank_valid[bank] ? bank_data[bank] : 0;
  }
  return corners;
}

Vec3i32 neighbour_position(const Vec3i32& pos, int axis, int sign, const DatapathConfig& cfg) {
  Vec3i32 p = pos;
  p[axis] += sign * (int32_t(1) << cfg.pos_frac_bits);
  return p;
}

}  // namespace leapcast::dp
