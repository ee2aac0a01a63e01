#include "leapcast/sc/sim_config.hpp"

#include <cmath>
#include <stdexcept>

namespace leapcast::sc {

namespace {
void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
}  // namespace

void SimConfig::validate() const {
  check(pipelines >= 1 && pipelines <= kMaxPipelines,
        "pipelines must be in [1, " + std::to_string(kMaxPipelines) + "]");
  check(rays_in_flight >= 1 && rays_in_flight <= kMaxRaysInFlight,
        "rays_in_flight must be in [1, " + std::to_string(kMaxRaysInFlight) + "]");
  check(voxel_mem_latency >= 1 && voxel_mem_latency <= 4096,
        "voxel_mem_latency must be in [1, 4096] cycles");
  check(ds_mem_latency >= 1 && ds_mem_latency <= 4096,
        "ds_mem_latency must be in [1, 4096] cycles");
  check(lut_latency >= 1 && lut_latency <= 64, "lut_latency must be in [1, 64] cycles");
  check(banks == 1 || banks == 2 || banks == 4 || banks == 8, "banks must be 1, 2, 4 or 8");
  check(mem_ports >= 1 && mem_ports <= 64, "mem_ports must be in [1, 64]");
  check(std::isfinite(clock_mhz) && clock_mhz >= 1.0 && clock_mhz <= 10000.0,
        "clock_mhz must be in [1, 10000]");
  check(quantum >= 1 && quantum <= (1 << 20), "quantum must be in [1, 2^20] cycles");
  for (size_t i = 0; i < unit_cycles.size(); ++i) {
    check(unit_cycles[i] >= 1 && unit_cycles[i] <= kMaxUnitCycles,
          std::string(hw::kLatencies[i].name) + " must be in [1, " +
              std::to_string(kMaxUnitCycles) + "] cycles");
  }
  check(memory == Memory::kBanks || memory == Memory::kCache, "memory must be banks or cache");
  check(ray_tile >= 0 && ray_tile <= 256, "ray_tile must be in [0, 256] pixels");
  check(ray_tile_rows >= 0 && ray_tile_rows <= 256, "ray_tile_rows must be in [0, 256] pixels");
  check(cache_ways >= 1 && cache_ways <= 64, "cache_ways must be in [1, 64]");
  check(cache_bricks >= cache_ways && cache_bricks <= (1 << 20) && cache_bricks % cache_ways == 0,
        "cache_bricks must be a multiple of cache_ways in [cache_ways, 2^20]");
  check(brick_log2 >= 1 && brick_log2 <= 4, "cache_brick_log2 must be in [1, 4]");
  check(cache_latency >= 1 && cache_latency <= 64, "cache_latency must be in [1, 64] cycles");
  check(dram_bytes_per_cycle >= 1 && dram_bytes_per_cycle <= 4096,
        "dram_bytes_per_cycle must be in [1, 4096]");
  check(dram_banks >= 1 && dram_banks <= 64, "dram_banks must be in [1, 64]");
  check(dram_row_bytes >= 64 && dram_row_bytes <= (1 << 20),
        "dram_row_bytes must be in [64, 2^20]");
  check(dram_row_hit_cycles >= 1 && dram_row_hit_cycles <= 4096,
        "dram_row_hit_cycles must be in [1, 4096]");
  check(dram_row_miss_cycles >= dram_row_hit_cycles && dram_row_miss_cycles <= 4096,
        "dram_row_miss_cycles must be in [dram_row_hit_cycles, 4096]");
  check(dram_brick_order == 0 || dram_brick_order == 1,
        "dram_brick_order must be 0 (linear) or 1 (Morton)");
  check(ray_end_early == 0 || ray_end_early == 1, "ray_end_early must be 0 (off) or 1 (on)");
  check(cache_prefetch_bricks >= 1 && cache_prefetch_bricks <= 16,
        "cache_prefetch_bricks must be in [1, 16]");
  check(cache_miss_slots >= 0 && cache_miss_slots <= 64, "cache_miss_slots must be in [0, 64]");
}

int* SimConfig::unit_latency_knob(std::string_view name) {
  for (size_t i = 0; i < unit_cycles.size(); ++i) {
    if (name == hw::kLatencies[i].name) return &unit_cycles[i];
  }
  return nullptr;
}

int SimConfig::unit_latency(std::string_view name) const {
  for (size_t i = 0; i < unit_cycles.size(); ++i) {
    if (name == hw::kLatencies[i].name) return unit_cycles[i];
  }
  throw std::invalid_argument("no unit latency named " + std::string(name));
}

std::string SimConfig::changed_unit_latency() const {
  for (size_t i = 0; i < unit_cycles.size(); ++i) {
    if (unit_cycles[i] != hw::kLatencies[i].value) return hw::kLatencies[i].name;
  }
  return "";
}

}  // namespace leapcast::sc
