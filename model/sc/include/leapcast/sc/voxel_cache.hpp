// The reuse memory system (SimConfig::memory == kCache): a per-pipeline voxel brick cache over a
// DRAM-like backing store shared by every pipeline.
//
// The volume lives in DRAM as bricks of B^3 voxels (B = 2^brick_log2, 16-bit words, bricks in
// x-fastest order, or in Morton order with dram_brick_order = 1), so a brick is one burst of
// 2*B^3 bytes. DRAM has dram_banks banks with one
// open row each; a read waits for its bank, pays dram_row_hit_cycles or dram_row_miss_cycles, then
// holds the shared data bus for bytes / dram_bytes_per_cycle cycles (the bandwidth limit), in the
// order the reads were issued. A row change ties its bank up for the difference of the two
// latencies; reads to an open row pipeline.
//
// The cache holds cache_bricks bricks, cache_ways-way set associative with LRU replacement. Its
// data array is interleaved over 64 banks by (x & 3, y & 3, z & 3), so any box of up to 4x4x4
// voxels (a sample's cell together with the six neighbour cells of its central gradient) reads
// each bank at most once: one access per cycle, of cache_latency cycles, when every brick it
// touches is resident. A miss allocates the missing bricks, requests them from DRAM (merging with
// a fill already in flight) and forwards the data to the waiting ray when the last one arrives,
// so a ray never waits on a brick twice.
#pragma once

#include <cstdint>
#include <vector>

#include "leapcast/dp/frame.hpp"
#include "leapcast/sc/counters.hpp"
#include "leapcast/sc/sim_config.hpp"

namespace leapcast::sc {

class Dram {
 public:
  explicit Dram(const SimConfig& sim);
  // A read of `bytes` at byte address `addr` issued in cycle `now`; returns the cycle its data
  // has arrived.
  uint64_t read(uint64_t addr, uint32_t bytes, uint64_t now, FrameCounters& cnt);

 private:
  const SimConfig& sim_;
  uint64_t bus_free_ = 0;
  std::vector<int64_t> open_row_;
  std::vector<uint64_t> bank_free_;
};

// The byte address of brick (x, y, z) in the backing store of a volume with `bricks` bricks per
// axis (SimConfig::dram_brick_order, brick_log2).
uint64_t dram_brick_address(const SimConfig& sim, const dp::Vec3i32& bricks, int x, int y, int z);

class VoxelCache {
 public:
  VoxelCache(const SimConfig& sim, const dp::Vec3i32& dims);
  // The voxels [lo, hi] (inclusive, clamped to the volume) in cycle `now`: returns `now` when
  // every brick they touch is resident, else the cycle the last missing brick arrives.
  uint64_t access(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram, FrameCounters& cnt);
  // Requests the bricks of [lo, hi] that are not resident, without waiting for them.
  void prefetch(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram, FrameCounters& cnt);

 private:
  // Calls f(line, missed) for every brick of [lo, hi], allocating (and requesting) the missing.
  template <typename F>
  void for_bricks(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram, FrameCounters& cnt,
                  F&& f);
  struct Line {
    int64_t tag = -1;  // brick index
    uint64_t ready = 0;
    uint64_t used = 0;
  };
  const SimConfig& sim_;
  dp::Vec3i32 dims_;
  dp::Vec3i32 bricks_;  // bricks per axis
  int sets_ = 1;
  std::vector<Line> lines_;
  uint64_t stamp_ = 0;
  // Bricks this cache has fetched at least once (model bookkeeping for cache_refetches).
  std::vector<bool> fetched_;
};

}  // namespace leapcast::sc
