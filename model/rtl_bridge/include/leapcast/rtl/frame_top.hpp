// A whole frame on the Verilated leapcast_frame_top (rtl/leapcast_frame_top.sv): the RTL ray
// pipelines, schedulers, bank arbiters and brick caches, against a C++ memory model that holds
// the voxel and distance banks (or the caches' data arrays), the LUTs and the frame buffer and
// answers each request a fixed latency later. With memory=cache the DRAM behind the caches is
// the SystemC model's own timing code (sc::Dram), called in the order the SystemC model calls
// it. The clock is stepped from a C++ loop, one cycle per iteration.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "leapcast/dp/frame.hpp"
#include "leapcast/dp/trace.hpp"
#include "leapcast/hw/config.hpp"
#include "leapcast/sc/sim_config.hpp"

namespace leapcast::rtl {

// The size the frame top is built with; the knobs below choose up to these at run time.
inline constexpr int kFrameTopMaxPipelines = 4;
inline constexpr int kFrameTopMaxSlots = hw::kRtlRaySlots;
// The brick cache is built with the JSON's ways and sets (leapcast_brick_cache's defaults).
inline constexpr int kFrameTopMaxCacheWays = hw::kCacheWays;
inline constexpr int kFrameTopMaxCacheSets = hw::kCacheBricks / hw::kCacheWays;
// The brick cache's prefetch boxes per lookup (cache_prefetch_bricks) it is built for.
inline constexpr int kFrameTopMaxPrefetchBricks = 4;
// The stages of a ray pipeline, in sc::Stage order (leapcast_ray_sched's ST_*).
inline constexpr int kFrameTopStages = 15;

// The device knobs the RTL frame top takes, with the SystemC model's (sc::SimConfig) meaning.
struct FrameTopConfig {
  int pipelines = 4;
  int rays_in_flight = 64;
  int banks = 8;
  int mem_ports = 1;
  int voxel_mem_latency = 20;
  int ds_mem_latency = 20;
  int lut_latency = 1;
  // Off: a device without skip units, which takes pure frames only (their cycles are the same:
  // a pure frame never issues to the skip stages).
  bool skip_unit = true;
  bool cell_reuse = true;
  bool gradient_block = true;
  int ray_tile = 0;            // 0: pixels interleaved over the pipelines; N: N wide tiles (<= 256)
  int ray_tile_rows = 0;       // their height (<= 256; 0: N, square tiles)
  bool ray_end_early = false;  // the loop test in the write-backs (sc::SimConfig::ray_end_early)
  bool ray_wave_sync = hw::kRayWaveSync != 0;  // rays start in waves (sc::SimConfig::ray_wave_sync)
  // memory=cache (sc::SimConfig::Memory::kCache) and its knobs.
  bool cache = false;
  int cache_bricks = hw::kCacheBricks;
  int cache_ways = hw::kCacheWays;
  int brick_log2 = hw::kCacheBrickLog2;
  int cache_latency = hw::kCacheLatency;
  bool cache_prefetch = true;
  int cache_prefetch_bricks = hw::kCachePrefetchBricks;  // 1..kFrameTopMaxPrefetchBricks
  int cache_miss_slots = 0;                              // sc::SimConfig::cache_miss_slots, 0..64
  int dram_bytes_per_cycle = hw::kDramBytesPerCycle;
  int dram_banks = hw::kDramBanks;
  int dram_row_bytes = hw::kDramRowBytes;
  int dram_row_hit_cycles = hw::kDramRowHitCycles;
  int dram_row_miss_cycles = hw::kDramRowMissCycles;
  int dram_brick_order = hw::kDramBrickOrder;  // 0 linear, 1 Morton (sc::dram_brick_address)
};

// The one conversion between these knobs and the SystemC model's (same names, same meaning):
// `frame_top_config` takes the knobs the frame top has (the driver checks the others), and
// `sim_config` gives the model's configuration of the same device, the knobs the frame top does
// not have at the model's defaults (the JSON's).
FrameTopConfig frame_top_config(const sc::SimConfig& s);
sc::SimConfig sim_config(const FrameTopConfig& c);

struct FrameTopResult {
  uint64_t cycles = 0;  // the frame's cycles, as the SystemC model counts them
  uint64_t iterations = 0, samples = 0, shaded = 0, leaps = 0, hit_steps = 0;
  uint64_t rays = 0, rays_hit = 0, terminated = 0;
  // memory=cache: the caches' and the DRAM's counters (sc::FrameCounters' names).
  uint64_t cache_brick_hits = 0, cache_brick_misses = 0;
  uint64_t cache_access_hits = 0, cache_access_misses = 0, cache_prefetches = 0;
  uint64_t dram_bytes = 0, dram_row_hits = 0, dram_row_misses = 0;
  uint64_t dram_bank_wait_cycles = 0, dram_bus_wait_cycles = 0, dram_bus_cycles = 0;
  // memory=cache with miss slots: the RTL's counters of parked misses and second turns.
  uint64_t cache_miss_parks = 0, cache_replays = 0;
  // The counters the cost model prices (model/cost), with sc::FrameCounters' meaning. The
  // operations each stage issued are the RTL's issue strobes, summed by the harness; the voxel
  // and gradient words are the RTL's bank reads per request (a fused gradient's neighbour words
  // under memory=cache counted by the harness at the cache's data arrays); the distance, LUT,
  // specular and frame-buffer words are counted by the harness's memories as they answer.
  uint64_t voxel_reads = 0, gradient_reads = 0, distance_reads = 0;
  uint64_t lut_reads = 0, spec_reads = 0, fb_writes = 0;
  std::array<uint64_t, kFrameTopStages> stage_ops{};  // sc::Stage order
  uint64_t simulated_cycles = 0;  // clock cycles stepped, start and drain included
};

// Renders one frame into `framebuffer` (img_w * img_h RGBA8, row-major). `fst_path` non-empty
// writes the RTL's waveform there. Throws std::invalid_argument for knobs outside the build's
// range and std::runtime_error if the frame does not finish.
FrameTopResult run_frame_top(const dp::FrameRegs& regs, const dp::DeviceMemory& mem,
                             const FrameTopConfig& cfg, uint8_t* framebuffer,
                             const std::string& fst_path = {});

}  // namespace leapcast::rtl
