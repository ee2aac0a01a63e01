// What the accelerator counts in a frame, and the register window the driver reads it through.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "leapcast/sc/sim_config.hpp"

namespace leapcast::sc {

// The stages of one ray pipeline, in dataflow order. Each is one unit with its own counters.
enum class Stage : uint8_t {
  kRaySetup,    // ray generator output -> ray state (dp::ray_setup)
  kPosition,    // loop control and sample position (dp::position_at)
  kSkip,        // skip unit, address channel: nearest voxel and Ds word (dp::skip_address)
  kSkipDecide,  // skip unit, decision channel: leap or sample (dp::skip)
  kDsMem,       // distance memory port
  kAddress,     // sample addressing (dp::sample_address, dp::neighbour_position)
  kVoxMem,      // voxel memory port (sample and gradient fetches)
  kInterp,      // trilinear interpolation (dp::trilinear)
  kClassify,    // LUT index, classification LUT read and unpack (dp::lut_index, dp::classify)
  kGradient,    // dp::gradient_central / dp::gradient_cell
  kShadeCos,    // |N.L| (dp::shade_cosine)
  kSpecLut,     // specular LUT read (Phong only)
  kShade,       // dp::shade
  kComposite,   // dp::composite with early termination
  kPixel,       // dp::pixel_of and the frame-buffer write
  kCount
};
inline constexpr int kStageCount = int(Stage::kCount);
const char* stage_name(Stage s);

struct StageCounters {
  uint64_t busy = 0;   // cycles the unit issued an operation or was served reads
  uint64_t stall = 0;  // cycles an operation waited at the unit's input (unit or bank busy)
  uint64_t ops = 0;    // operations issued
  uint64_t built = 0;  // instances constructed for the frame (0: the frame does not need it)
};

struct FrameCounters {
  uint64_t cycles = 0;  // START to the last pixel written
  uint64_t rays = 0, rays_hit = 0, terminated = 0;
  uint64_t iterations = 0, samples = 0, shaded = 0, leaps = 0, hit_steps = 0;
  // Memory words read, by kind.
  uint64_t voxel_reads = 0;           // sample fetches (up to 8 words each)
  uint64_t gradient_reads = 0;        // central-difference neighbour fetches
  uint64_t distance_reads = 0;        // skip unit (1 word) and paper-mode Ds cells (up to 8 words)
  uint64_t lut_reads = 0;             // classification LUT
  uint64_t spec_reads = 0;            // specular LUT
  uint64_t fb_writes = 0;             // frame-buffer words
  uint64_t bank_conflict_cycles = 0;  // memory-stage cycles that waited for a bank port
  uint64_t cell_reuses = 0;           // sample fetches served by the ray's cell register
  uint64_t block_reuses = 0;          // gradient blocks served by the ray's neighbourhood register
  uint64_t ray_slot_idle = 0;         // slot-cycles with no ray (pipeline draining at frame end)
  // memory=cache (voxel_cache.hpp): accesses served at once or after a fill, bricks found or
  // fetched, and the backing store's traffic and row-buffer outcomes.
  uint64_t cache_access_hits = 0, cache_access_misses = 0;
  uint64_t cache_brick_hits = 0, cache_brick_misses = 0;
  uint64_t cache_prefetches = 0;  // bricks requested ahead of the ray (cache_prefetch)
  uint64_t dram_bytes = 0, dram_row_hits = 0, dram_row_misses = 0;
  // Where the memory=cache time goes: evicted valid lines, misses on bricks fetched before
  // (capacity or conflict, the rest are compulsory), accesses that missed no brick but waited for
  // one in flight, the cycles accesses waited in all, and the DRAM's cycles waiting for a busy
  // bank, waiting for the in-order data bus, and moving data.
  uint64_t cache_evictions = 0, cache_refetches = 0, cache_inflight_waits = 0;
  uint64_t cache_wait_cycles = 0;
  // cache_miss_slots: misses parked in a miss slot (no second turn), and the voxel-stage turns
  // spent on a second try after a fill (misses that found every slot taken, or no slots).
  uint64_t cache_miss_parks = 0, cache_replays = 0;
  uint64_t dram_bank_wait_cycles = 0, dram_bus_wait_cycles = 0, dram_bus_cycles = 0;
  std::array<StageCounters, kStageCount> stage{};  // summed over pipelines
  std::array<uint64_t, kMaxPipelines> pipe_rays{};
  std::array<uint64_t, kMaxPipelines> pipe_done_cycle{};
  // Simulation effort, not hardware: SystemC wake-ups of the frame engine and datapath unit
  // calls. A frame that needs fewer units makes fewer of both.
  uint64_t activations = 0;
  uint64_t unit_calls = 0;
};

// Every counter as (name, value) in the fixed order of the counter window.
std::vector<std::pair<std::string, uint64_t>> counter_list(const FrameCounters& c);
std::vector<std::string> counter_names();

// The counter window of the register space: counter k (in counter_list order) is a 64-bit value
// at kCounterWindow + 8k (low word) and + 8k + 4 (high word); kCounterCount reads the count.
// An extension of the generated register map, kept apart from its CNT_* registers.
inline constexpr uint32_t kCounterCount = 0x7FC;
inline constexpr uint32_t kCounterWindow = 0x800;

}  // namespace leapcast::sc
