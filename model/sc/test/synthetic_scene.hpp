// A small synthetic device image (voxels, Ds, LUT, specular LUT) and frame registers built by
// hand, so the model can be tested without the driver's program compiler.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "leapcast/dp/datapath.hpp"
#include "leapcast/sc/sim_top.hpp"

namespace leapcast::sc::test {

// A 12x12x24 unit-spacing volume: tissue (1500) for z >= wall_z and on the x = 11 plane, a
// bumpy floor on y = 0, air elsewhere; an exact brute-force Ds; a LUT transparent below 1000.
struct SyntheticScene {
  dp::Vec3i32 dims{12, 12, 24};
  std::array<std::vector<uint16_t>, 8> vox, ds;
  std::vector<uint64_t> lut;
  std::array<uint32_t, 1025> spec{};

  explicit SyntheticScene(int wall_z);
  dp::DeviceMemory memory() const;
};

// A w x h frame from `eye` (index space) looking along +z with a 53-degree field of view.
dp::FrameRegs synthetic_frame(const SyntheticScene& s, std::array<double, 3> eye, int w, int h,
                              double step, dp::FrameFlags flags);

// Device memory map used by the tests.
struct MemoryMap {
  uint64_t vox = 0, ds = 0, stride = 0, lut = 0, spec = 0, fb = 0;
};
MemoryMap load_scene(SimTop& sim, const SyntheticScene& s);

struct FrameOut {
  std::vector<uint8_t> rgba;
  FrameCounters counters;
  uint32_t status = 0;
};
FrameOut run_frame(SimTop& sim, const MemoryMap& map, const dp::FrameRegs& regs);

// The reference: dp::trace_ray over every pixel.
struct Reference {
  std::vector<uint8_t> rgba;
  uint64_t iterations = 0, samples = 0, shaded = 0, leaps = 0, terminated = 0, hit = 0;
};
Reference reference_frame(const SyntheticScene& s, const dp::FrameRegs& regs);

}  // namespace leapcast::sc::test
