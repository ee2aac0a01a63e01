#include "leapcast/sc/voxel_cache.hpp"

#include <algorithm>

namespace leapcast::sc {

Dram::Dram(const SimConfig& sim)
    : sim_(sim), open_row_(size_t(sim.dram_banks), -1), bank_free_(size_t(sim.dram_banks), 0) {}

uint64_t Dram::read(uint64_t addr, uint32_t bytes, uint64_t now, FrameCounters& cnt) {
  const int64_t row = int64_t(addr / uint64_t(sim_.dram_row_bytes));
  const size_t bank = size_t(row % sim_.dram_banks);
  const uint64_t start = std::max(now, bank_free_[bank]);
  const bool hit = open_row_[bank] == row;
  ++(hit ? cnt.dram_row_hits : cnt.dram_row_misses);
  open_row_[bank] = row;
  const uint64_t data =
      start + uint64_t(hit ? sim_.dram_row_hit_cycles : sim_.dram_row_miss_cycles);
  const uint64_t first = std::max(data, bus_free_);
  const uint64_t beats = (uint64_t(bytes) + uint64_t(sim_.dram_bytes_per_cycle) - 1) /
                         uint64_t(sim_.dram_bytes_per_cycle);
  cnt.dram_bank_wait_cycles += start - now;
  cnt.dram_bus_wait_cycles += first - data;
  cnt.dram_bus_cycles += beats;
  bus_free_ = first + beats;
  // A bank is tied up by a row change (precharge and activate); reads to its open row pipeline.
  bank_free_[bank] =
      hit ? start : start + uint64_t(sim_.dram_row_miss_cycles - sim_.dram_row_hit_cycles);
  cnt.dram_bytes += bytes;
  return first + beats;
}

VoxelCache::VoxelCache(const SimConfig& sim, const dp::Vec3i32& dims) : sim_(sim), dims_(dims) {
  const int b = 1 << sim.brick_log2;
  for (int a = 0; a < 3; ++a) bricks_[a] = (dims[a] + b - 1) / b;
  sets_ = std::max(1, sim.cache_bricks / sim.cache_ways);
  lines_.assign(size_t(sets_) * size_t(sim.cache_ways), Line{});
  fetched_.assign(size_t(bricks_[0]) * size_t(bricks_[1]) * size_t(bricks_[2]), false);
}

namespace {
// Spreads the low 10 bits of v to every third bit.
uint64_t spread3(uint64_t v) {
  uint64_t r = 0;
  for (int i = 0; i < 10; ++i) r |= ((v >> i) & 1u) << (3 * i);
  return r;
}
}  // namespace

uint64_t dram_brick_address(const SimConfig& sim, const dp::Vec3i32& bricks, int x, int y, int z) {
  const uint64_t brick_bytes = 2u << (3 * sim.brick_log2);
  if (sim.dram_brick_order == 1) {
    // Morton: x, y, z bits interleaved from bit 0, so a DRAM row holds a compact 3-D block of
    // bricks and the next blocks along any axis map to other banks.
    return (spread3(uint64_t(x)) | spread3(uint64_t(y)) << 1 | spread3(uint64_t(z)) << 2) *
           brick_bytes;
  }
  return uint64_t((int64_t(z) * bricks[1] + y) * bricks[0] + x) * brick_bytes;
}

template <typename F>
void VoxelCache::for_bricks(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram,
                            FrameCounters& cnt, F&& f) {
  const int s = sim_.brick_log2;
  const uint32_t brick_bytes = 2u << (3 * s);
  dp::Vec3i32 blo{}, bhi{};
  for (int a = 0; a < 3; ++a) {
    blo[a] = std::clamp(lo[a], 0, dims_[a] - 1) >> s;
    bhi[a] = std::clamp(hi[a], 0, dims_[a] - 1) >> s;
  }
  for (int z = blo[2]; z <= bhi[2]; ++z) {
    for (int y = blo[1]; y <= bhi[1]; ++y) {
      for (int x = blo[0]; x <= bhi[0]; ++x) {
        const int64_t id = (int64_t(z) * bricks_[1] + y) * bricks_[0] + x;
        // Set index: a hash of the three brick coordinates (XOR of their bits in hardware), so
        // that the bricks of a tile's column, which share x and y, spread over every set.
        const uint64_t h =
            (uint64_t(x) * 73856093u) ^ (uint64_t(y) * 19349663u) ^ (uint64_t(z) * 83492791u);
        Line* set = &lines_[size_t(h % uint64_t(sets_)) * size_t(sim_.cache_ways)];
        Line* line = nullptr;
        Line* victim = set;
        for (int w = 0; w < sim_.cache_ways; ++w) {
          if (set[w].tag == id) line = &set[w];
          if (set[w].used < victim->used) victim = &set[w];
        }
        const bool missed = line == nullptr;
        if (missed) {
          line = victim;
          if (line->tag >= 0) ++cnt.cache_evictions;
          line->tag = id;
          line->ready =
              dram.read(dram_brick_address(sim_, bricks_, x, y, z), brick_bytes, now, cnt);
          // A brick fetched before and evicted since: a capacity or conflict miss, not a
          // compulsory one.
          if (fetched_[size_t(id)]) ++cnt.cache_refetches;
          fetched_[size_t(id)] = true;
        }
        line->used = ++stamp_;
        f(*line, missed);
      }
    }
  }
}

uint64_t VoxelCache::access(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram,
                            FrameCounters& cnt) {
  uint64_t ready = now;
  bool missed = false;
  for_bricks(lo, hi, now, dram, cnt, [&](const Line& line, bool miss) {
    ++(miss ? cnt.cache_brick_misses : cnt.cache_brick_hits);
    missed = missed || miss;
    ready = std::max(ready, line.ready);
  });
  ++(ready > now || missed ? cnt.cache_access_misses : cnt.cache_access_hits);
  if (ready > now && !missed) ++cnt.cache_inflight_waits;
  cnt.cache_wait_cycles += ready - now;
  return ready;
}

void VoxelCache::prefetch(dp::Vec3i32 lo, dp::Vec3i32 hi, uint64_t now, Dram& dram,
                          FrameCounters& cnt) {
  for_bricks(lo, hi, now, dram, cnt, [&](const Line&, bool miss) {
    if (miss) ++cnt.cache_prefetches;
  });
}

}  // namespace leapcast::sc
