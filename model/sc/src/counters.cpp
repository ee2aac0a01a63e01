#include "leapcast/sc/counters.hpp"

namespace leapcast::sc {

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::kRaySetup:
      return "ray_setup";
    case Stage::kPosition:
      return "position";
    case Stage::kSkip:
      return "skip";
    case Stage::kSkipDecide:
      return "skip_decide";
    case Stage::kDsMem:
      return "ds_mem";
    case Stage::kAddress:
      return "address";
    case Stage::kVoxMem:
      return "vox_mem";
    case Stage::kInterp:
      return "interp";
    case Stage::kClassify:
      return "classify";
    case Stage::kGradient:
      return "gradient";
    case Stage::kShadeCos:
      return "shade_cos";
    case Stage::kSpecLut:
      return "spec_lut";
    case Stage::kShade:
      return "shade";
    case Stage::kComposite:
      return "composite";
    case Stage::kPixel:
      return "pixel";
    case Stage::kCount:
      break;
  }
  return "?";
}

std::vector<std::pair<std::string, uint64_t>> counter_list(const FrameCounters& c) {
  std::vector<std::pair<std::string, uint64_t>> v = {
      {"cycles", c.cycles},
      {"rays", c.rays},
      {"rays_hit", c.rays_hit},
      {"rays_terminated", c.terminated},
      {"iterations", c.iterations},
      {"samples", c.samples},
      {"shaded", c.shaded},
      {"leaps", c.leaps},
      {"hit_steps", c.hit_steps},
      {"mem.voxel_reads", c.voxel_reads},
      {"mem.gradient_reads", c.gradient_reads},
      {"mem.distance_reads", c.distance_reads},
      {"mem.lut_reads", c.lut_reads},
      {"mem.spec_reads", c.spec_reads},
      {"mem.fb_writes", c.fb_writes},
      {"mem.bank_conflict_cycles", c.bank_conflict_cycles},
      {"mem.cell_reuses", c.cell_reuses},
      {"mem.block_reuses", c.block_reuses},
      {"sched.ray_slot_idle", c.ray_slot_idle},
      {"mem.cache_access_hits", c.cache_access_hits},
      {"mem.cache_access_misses", c.cache_access_misses},
      {"mem.cache_brick_hits", c.cache_brick_hits},
      {"mem.cache_brick_misses", c.cache_brick_misses},
      {"mem.cache_prefetches", c.cache_prefetches},
      {"mem.dram_bytes", c.dram_bytes},
      {"mem.dram_row_hits", c.dram_row_hits},
      {"mem.dram_row_misses", c.dram_row_misses},
  };
  for (int s = 0; s < kStageCount; ++s) {
    const std::string n = std::string("unit.") + stage_name(Stage(s));
    v.emplace_back(n + ".built", c.stage[s].built);
    v.emplace_back(n + ".busy", c.stage[s].busy);
    v.emplace_back(n + ".stall", c.stage[s].stall);
    v.emplace_back(n + ".ops", c.stage[s].ops);
  }
  for (int p = 0; p < kMaxPipelines; ++p) {
    const std::string n = "pipe" + std::to_string(p);
    v.emplace_back(n + ".rays", c.pipe_rays[p]);
    v.emplace_back(n + ".done_cycle", c.pipe_done_cycle[p]);
  }
  v.emplace_back("sim.activations", c.activations);
  v.emplace_back("sim.unit_calls", c.unit_calls);
  // Appended after the original window so that earlier counters keep their window index.
  v.emplace_back("mem.cache_evictions", c.cache_evictions);
  v.emplace_back("mem.cache_refetches", c.cache_refetches);
  v.emplace_back("mem.cache_inflight_waits", c.cache_inflight_waits);
  v.emplace_back("mem.cache_wait_cycles", c.cache_wait_cycles);
  v.emplace_back("mem.dram_bank_wait_cycles", c.dram_bank_wait_cycles);
  v.emplace_back("mem.dram_bus_wait_cycles", c.dram_bus_wait_cycles);
  v.emplace_back("mem.dram_bus_cycles", c.dram_bus_cycles);
  v.emplace_back("mem.cache_miss_parks", c.cache_miss_parks);
  v.emplace_back("mem.cache_replays", c.cache_replays);
  return v;
}

std::vector<std::string> counter_names() {
  std::vector<std::string> names;
  for (auto& [n, v] : counter_list(FrameCounters{})) names.push_back(n);
  return names;
}

}  // namespace leapcast::sc
