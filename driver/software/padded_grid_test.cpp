#include "padded_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

namespace leapcast::software {
namespace {

TEST(PaddedGrid, VolumeIsConvertedAndSurroundedByZeros) {
  Volume v;
  v.dims = {3, 2, 2};
  v.hu = {-2000, -1024, 0, 100, 3071, 5000, -1, 1, 2, 3, 4, 5};
  const PaddedVolume g = pad_volume(v);
  const PaddedLayout& L = g.layout;
  EXPECT_EQ(L.padded, glm::ivec3(3 + 2 * kPad, 2 + 2 * kPad, 2 + 2 * kPad));
  const auto value = [&](int x, int y, int z) -> int {
    return v.contains(x, y, z) ? voxel12(v.at(x, y, z)) : 0;
  };
  for (int z = -kPad + 1; z < 2 + kPad - 1; ++z) {
    for (int y = -kPad + 1; y < 2 + kPad - 1; ++y) {
      for (int x = -kPad + 1; x < 3 + kPad - 1; ++x) {
        const VoxelRecord& r = g.records[L.index(x, y, z)];
        EXPECT_EQ(r.v, value(x, y, z)) << x << "," << y << "," << z;
        EXPECT_EQ(r.dx, value(x + 1, y, z) - value(x - 1, y, z));
        EXPECT_EQ(r.dy, value(x, y + 1, z) - value(x, y - 1, z));
        EXPECT_EQ(r.dz, value(x, y, z + 1) - value(x, y, z - 1));
        int m = 0;
        for (int k = 0; k < 8; ++k)
          m = std::max(m, value(x + (k & 1), y + (k >> 1 & 1), z + (k >> 2)));
        EXPECT_EQ(g.cell_max[L.index(x, y, z)], m);
      }
    }
  }
  EXPECT_EQ(g.records[L.index(0, 0, 0)].v, 0);
  EXPECT_EQ(g.records[L.index(2, 1, 0)].v, 4095);
}

TEST(PaddedGrid, CellDistanceIsTheChessboardDistanceToTheNearestVisibleCell) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    Volume v;
    v.dims = {9 + 20 * trial, 7, 6 + 2 * trial};
    v.hu.resize(size_t(v.dims.x) * v.dims.y * v.dims.z);
    // Sparse dense voxels in air, so that distances of several cells occur.
    for (auto& h : v.hu) h = int16_t(rng() % 40 == 0 ? 200 : -1000);
    const PaddedVolume g = pad_volume(v);
    const int transparent_max = voxel12(-500);
    const GridVector<uint8_t> cd = cell_distance(g, transparent_max);
    const PaddedLayout& L = g.layout;
    const glm::ivec3 n = L.padded;
    const auto at = [&](int x, int y, int z) {
      return size_t(z * L.stride_z + y * L.stride_y + x);
    };
    for (int z = 0; z < n.z; ++z) {
      for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
          int want = kCellDistanceCap;
          for (int c = 0; c < n.z; ++c) {
            for (int b = 0; b < n.y; ++b) {
              for (int a = 0; a < n.x; ++a) {
                if (g.cell_max[at(a, b, c)] <= transparent_max) continue;
                want =
                    std::min(want, std::max({std::abs(a - x), std::abs(b - y), std::abs(c - z)}));
              }
            }
          }
          ASSERT_EQ(int(cd[at(x, y, z)]), want) << x << "," << y << "," << z;
        }
      }
    }
  }
}

TEST(PaddedGrid, DistanceRoundsDownAndSaturates) {
  DistanceField f;
  f.dims = {4, 1, 1};
  f.spacing_mm = {0.5, 0.7, 1.0};
  f.ds_mm = {0.0, 1.2345f, 1e9f, std::nanf("")};
  const PaddedDistance d = pad_distance(f, 0.25 / 128);
  const auto decoded = [&](int x) { return d.units[d.layout.index(x, 0, 0)] * d.unit_mm; };
  EXPECT_EQ(decoded(0), 0.0);
  EXPECT_LE(decoded(1), 1.2345f);
  EXPECT_GT(decoded(1), 1.2345f - d.unit_mm);
  EXPECT_EQ(decoded(2), d.max_mm);
  EXPECT_EQ(decoded(3), 0.0);
  EXPECT_EQ(d.units[d.layout.index(-1, 0, 0)], 0);
  EXPECT_EQ(d.units[d.layout.index(4, 0, 0)], 0);
}

}  // namespace
}  // namespace leapcast::software
