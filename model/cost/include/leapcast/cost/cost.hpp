// The accelerator's cost from its frame counters: energy per frame by action, memory traffic and
// bandwidth, memory sizes and area, and the logic area and clock from synthesis results. Plain
// C++ below the driver, so the driver's --stats and the design-space sweep price a frame the same
// way. The figures per action live in rtl/config/leapcast_hw.json (sections energy and
// memory_cost); docs/cost.md says where each comes from.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace leapcast::cost {

// A frame's counters by name, as the hardware driver reports them (unit.<stage>.ops, mem.*,
// dma_in_bytes, cycles, clock_mhz, ...). A counter that is absent reads 0.
using Counters = std::map<std::string, double>;

struct EnergyPart {
  std::string action;  // a key of the energy section: voxel_read, interpolation, ...
  double count = 0;    // actions in the frame
  double pj = 0;       // count x energy per action
};

struct FrameEnergy {
  std::vector<EnergyPart> parts;  // every action of the table except dma_byte, fixed order
  double total_pj = 0;            // the frame on a device that holds its data (no uploads)
  double dma_pj = 0;              // the frame's uploads (0 once the volume is resident)
};

// Dynamic energy only: leakage is not modelled (docs/cost.md).
FrameEnergy frame_energy(const Counters& c);

// Memory traffic of a frame in bytes, by memory, from the mem.* word counters and the word widths
// of the configuration.
struct Traffic {
  double voxel = 0, distance = 0, lut = 0, spec = 0, fb = 0;
  double total() const { return voxel + distance + lut + spec + fb; }
};
Traffic frame_traffic(const Counters& c);

// What the device must hold for one frame, and its area as on-chip SRAM at the configured
// density. The voxel and distance banks are off-chip DRAM (their energy is priced so); their SRAM
// area is still given, to show why.
struct MemoryConfig {
  int dims[3] = {0, 0, 0};  // the volume held
  bool distance = true;     // the distance banks are held (a device with a skip unit)
  int pipelines = 1;
  int rays_in_flight = 1;  // per pipeline
  int image_w = 0, image_h = 0;
  double cache_bytes = 0;    // memory=cache: each pipeline's brick cache (0 with memory=banks)
  int cache_miss_slots = 0;  // memory=cache: each pipeline's miss slots (> 0: the bound's bits)
};
struct MemoryItem {
  std::string name;  // voxel_banks, distance_banks, lut, spec_lut, ray_slots, frame_buffer,
                     // voxel_cache, cache_miss_bound
  double bytes = 0;
  double sram_mm2 = 0;
  bool on_chip = true;
};
struct MemoryArea {
  std::vector<MemoryItem> items;
  double on_chip_mm2 = 0;     // LUT, specular LUT, ray slots, frame buffer, voxel caches
  double off_chip_mb = 0;     // voxel and distance banks, MiB
  double banks_sram_mm2 = 0;  // the banks if they were on-chip SRAM
};
MemoryArea memory_area(const MemoryConfig& m);

// rtl/synth/results.json (written by the synthesis flow): the figures the sweep needs.
struct SynthResults {
  double ge_area_um2 = 0;   // area of one gate equivalent
  double pipeline_ge = 0;   // one pipeline with its skip unit
  double skip_unit_ge = 0;  // units.leapcast_skip_unit.ge
  double shared_ge = 0;     // logic all pipelines share once (shared.ge: the bank arbiters), or 0
  double fmax_mhz = 0;      // the slowest stage's, pipeline and shared logic
  std::string tool;
  int node_nm = 0;
  // Logic area of `pipelines` pipelines and the logic they share, in mm^2, without the skip
  // units when `skip_unit` is off.
  double logic_mm2(int pipelines, bool skip_unit) const;
};
// Reads the file; nullopt if it does not exist. Throws std::invalid_argument naming the file and
// the field for a file that exists but is not a valid results file (callers above the driver turn
// it into an InputError).
std::optional<SynthResults> load_synth_results(const std::string& path);

}  // namespace leapcast::cost
