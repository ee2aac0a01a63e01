// The cycle model of one ray pipeline: a ray scheduler with R ray slots and the stages of
// counters.hpp, each a unit with an input queue, a fixed latency and a throughput of one
// operation per cycle (the memory stages: as many reads as the shared bank ports grant).
//
// Every ray runs exactly the unit sequence of dp::trace_ray, one operation at a time; the R
// slots interleave in the stages to hide the memory latency (a barrel-processor pipeline).
// Stages the frame does not need (flags) are not constructed and never touched.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <queue>
#include <vector>

#include "leapcast/dp/datapath.hpp"
#include "leapcast/sc/bank_ports.hpp"
#include "leapcast/sc/counters.hpp"
#include "leapcast/sc/sim_config.hpp"
#include "leapcast/sc/units.hpp"
#include "leapcast/sc/voxel_cache.hpp"

namespace leapcast::sc {

// Everything the pipelines of a frame share, fixed from START to the interrupt.
struct FrameSetup {
  dp::FrameRegs regs;
  dp::DeviceMemory mem;
  uint8_t* framebuffer = nullptr;  // img_w * img_h RGBA8 pixels, row-major
  DatapathUnits* units = nullptr;
  SimConfig sim;
};

// Cycles from issue to result per stage. Memory stages add their configured read latency; the
// compute latencies are the model's assumption for a 200 MHz implementation (see
// docs/architecture.md).
std::array<int, kStageCount> stage_latencies(const SimConfig& sim);
// Words a gradient_block fetch reads per logical bank: the six neighbour cells' valid words
// less those of the sample cell `cell` (at most 3 per bank).
std::array<uint8_t, 8> gradient_block_words(const dp::AddressOut& cell,
                                            const std::array<dp::AddressOut, 6>& nb);
// Whether a frame with these flags needs the stage at all.
bool stage_needed(Stage s, const dp::FrameFlags& flags);

class Pipeline {
 public:
  // `dram` is the shared backing store of memory=cache (unused with memory=banks).
  Pipeline(int index, const FrameSetup& setup, BankPorts& vox_ports, BankPorts& ds_ports,
           Dram& dram, FrameCounters& counters);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Moves the operations whose latency has elapsed by `now` into their stage queues; returns
  // whether any stage has an operation to issue in cycle `now`.
  bool release(uint64_t now);
  // Cycle `now` of every constructed stage.
  void issue(uint64_t now);
  // The earliest cycle an operation in flight completes (UINT64_MAX when none is).
  uint64_t next_event() const;
  bool done() const { return active_ == 0; }
  int rays_in_flight() const { return active_; }
  uint64_t rays_done() const { return rays_done_; }
  // Slot-cycles without a ray up to `end` (slots that ran out of pixels).
  uint64_t idle_slot_cycles(uint64_t end) const;

 private:
  struct Ray;
  struct StageUnit;
  enum class Op : uint8_t;

  static Stage stage_of(Op op);
  bool start_ray(Ray& r);
  // The next pixel of this pipeline in ray order (SimConfig::ray_tile); false when none is left.
  bool next_pixel(uint16_t& px, uint16_t& py);
  // memory=cache: `r`'s voxel fetch in cycle `now`. Returns the cycle its data are there: `now`
  // when its bricks are resident (or its fill has arrived), the last fill's arrival when it
  // parks in a miss slot (cache_miss_slots), or kLeftStage when it must leave the stage and take
  // a second turn after its fill (then it is rescheduled for the fill's arrival).
  uint64_t cache_fetch(Ray& r, uint16_t slot, uint64_t now);
  static constexpr uint64_t kLeftStage = ~uint64_t(0);
  // Takes a miss slot until cycle `until` if one is free in cycle `now`.
  bool take_miss_slot(uint64_t now, uint64_t until);
  // ray_wave_sync: starts the next ray in every parked slot, ready in cycle `at`.
  void start_wave(uint64_t at);
  // Runs the datapath of `r`'s current operation and picks its next one: one function per
  // group of operations.
  void execute(Ray& r, uint64_t now);
  void execute_loop(Ray& r);
  void execute_sample(Ray& r);
  void execute_gradient(Ray& r);
  void execute_shade(Ray& r);
  void finish_ray(Ray& r);
  void next_iteration(Ray& r);
  // The operation after the index moved: the loop trip, or with ray_end_early the pixel write
  // of a ray past its end.
  Op loop_op(const Ray& r) const;
  void schedule(uint16_t slot, uint64_t ready);

  int index_;
  const FrameSetup& setup_;
  BankPorts& vox_ports_;
  BankPorts& ds_ports_;
  Dram& dram_;
  std::unique_ptr<VoxelCache> cache_;  // memory=cache
  // memory=cache with central-gradient shading: the sample's fetch brings the six neighbour
  // cells too, and the interpolation stage produces the seven values in one operation.
  bool fused_gradient_ = false;
  FrameCounters& cnt_;
  DatapathUnits& u_;
  std::array<int, kStageCount> latency_{};
  std::array<std::unique_ptr<StageUnit>, kStageCount> stages_;
  std::vector<StageUnit*> built_;
  std::vector<Ray> rays_;
  std::vector<uint64_t> slot_free_since_;
  std::vector<uint16_t> parked_;  // ray_wave_sync: slots whose ray finished, waiting for the wave
  // memory=cache: the fill arrival cycles of the rays in miss slots (a slot is free again in the
  // cycle its fill arrives).
  std::vector<uint64_t> miss_slot_until_;
  using Pending = std::pair<uint64_t, uint16_t>;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> pending_;
  uint64_t next_pixel_ = 0;
  uint64_t pixel_count_ = 0;
  int active_ = 0;
  int queued_ = 0;
  uint64_t rays_done_ = 0;
};

}  // namespace leapcast::sc
