// The knobs of the accelerator model. Defaults come from the generated hardware configuration
// (rtl/config/leapcast_hw.json), so the model, the RTL and the driver start from one source.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "leapcast/hw/config.hpp"

namespace leapcast::sc {

// Which implementation the datapath stages call: the plain C++ unit functions of
// model/datapath, or the Verilated SystemVerilog units of model/rtl_bridge.
enum class UnitImpl : uint8_t { kCpp, kRtl };

inline constexpr int kMaxPipelines = 16;
inline constexpr int kMaxRaysInFlight = 255;
inline constexpr int kMaxUnitCycles = 1024;

// The unit latencies of the latencies section of leapcast_hw.json, in hw::kLatencies order.
using UnitCycles = std::array<int, hw::kLatencies.size()>;
constexpr UnitCycles default_unit_cycles() {
  UnitCycles c{};
  for (size_t i = 0; i < c.size(); ++i) c[i] = hw::kLatencies[i].value;
  return c;
}

struct SimConfig {
  int pipelines = hw::kPipelines;
  int rays_in_flight = hw::kRaysInFlight;  // per pipeline
  int voxel_mem_latency = hw::kVoxelMemLatency;
  int ds_mem_latency = hw::kDsMemLatency;
  int lut_latency = hw::kLutLatency;
  // Physical banks of the voxel and distance memories. The data layout is always the 8 logical
  // banks of dp::bank_of; with fewer physical banks, logical bank b lives in b % banks and a
  // 2x2x2 fetch needs 8 / banks reads of each.
  int banks = hw::kBankCount;
  int mem_ports = hw::kVoxelMemPorts;  // reads per cycle per physical bank, shared by pipelines
  double clock_mhz = hw::kClockMhz;
  bool skip_unit = true;  // the device has a skip unit (without it, leap frames are rejected)
  // Each ray slot keeps the 8 corners of its last sample cell (and, with gradient_block, the 24
  // voxels around its last shaded cell); a sample in the same cell reads no memory (consecutive
  // samples share a cell when the step is shorter than a voxel).
  bool cell_reuse = hw::kCellReuse != 0;
  // A central gradient reads the 24 voxels around the sample cell (the six neighbour cells less
  // the sample cell, which the slot holds) as one request of 3 reads per bank.
  bool gradient_block = hw::kGradientBlock != 0;
  // The voxel memory system (voxel_cache.hpp): kBanks reads every fetch from the banked
  // on-chip memory above; kCache serves fetches from a per-pipeline brick cache over DRAM, and a
  // central gradient's neighbour cells come with the sample's cell in one access.
  enum class Memory : uint8_t { kBanks = 0, kCache = 1 };
  Memory memory = Memory(hw::kMemory);
  int ray_tile = hw::kRayTile;           // 0: pixels interleaved over pipelines; N: N x N tiles
  int ray_tile_rows = hw::kRayTileRows;  // with ray_tile = N > 0: tiles N wide and this high (0: N)
  // A pipeline starts new rays in waves: a slot whose ray finished waits until every slot's has,
  // so that rays cast together stay together (no drift apart in depth).
  bool ray_wave_sync = hw::kRayWaveSync != 0;
  // The loop test runs where the index advances, so a finished ray needs no last position trip
  // (the position stage then issues once per loop trip, not once more per ray).
  int ray_end_early = hw::kRayEndEarly;  // 0 off, 1 on
  int cache_bricks = hw::kCacheBricks;
  int cache_ways = hw::kCacheWays;
  int brick_log2 = hw::kCacheBrickLog2;
  int cache_latency = hw::kCacheLatency;
  // memory=cache: each access also requests the bricks one brick further along the ray's main
  // axis, without waiting for them.
  bool cache_prefetch = true;
  int cache_prefetch_bricks = hw::kCachePrefetchBricks;  // bricks ahead (1: the next one)
  // memory=cache: a lookup that misses parks its ray in one of these slots, so the voxel stage's
  // port serves the next ray at once and the fill hands the ray on without a second lookup turn
  // (0: the ray takes a second turn after its fill, as when every slot is taken).
  int cache_miss_slots = hw::kCacheMissSlots;
  int dram_bytes_per_cycle = hw::kDramBytesPerCycle;
  int dram_banks = hw::kDramBanks;
  int dram_row_bytes = hw::kDramRowBytes;
  int dram_row_hit_cycles = hw::kDramRowHitCycles;
  int dram_row_miss_cycles = hw::kDramRowMissCycles;
  int dram_brick_order = hw::kDramBrickOrder;  // 0 linear (x-fastest), 1 Morton
  // Cycles a pipeline model runs per SystemC wake-up (temporal decoupling). 1 when tracing.
  int quantum = 256;
  // Unit latencies, by their names in leapcast_hw.json (shade_cosine_cycles, ...): the cycle
  // model takes other values at run time; the RTL units are built with the JSON's.
  UnitCycles unit_cycles = default_unit_cycles();

  // The latency of the unit named `name`; throws std::invalid_argument for an unknown name.
  int unit_latency(std::string_view name) const;
  // The knob of the unit latency named `name`, or nullptr if there is none.
  int* unit_latency_knob(std::string_view name);
  // The first unit latency that differs from leapcast_hw.json, or "" if none does.
  std::string changed_unit_latency() const;

  // Throws std::invalid_argument naming the first knob outside its range (the driver turns it
  // into an InputError).
  void validate() const;
};

}  // namespace leapcast::sc
