// The whole ray as the hardware sequences it:
// ray set-up -> per iteration [skip -> address -> fetch -> interpolate -> classify
//   -> (non-transparent) gradient fetches -> shade -> composite] -> pixel.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"
#include "leapcast/dp/ray_setup.hpp"

namespace leapcast::dp {

// The device memories as flat arrays: 8 voxel banks (12-bit values in 16-bit words), 8 distance
// banks (Q10.6; may be empty in pure mode), the 4096-word classification LUT and the specular LUT.
struct PaddedGrid;
struct DeviceMemory {
  std::array<std::span<const uint16_t>, 8> voxel_banks{};
  std::array<std::span<const uint16_t>, 8> ds_banks{};
  std::span<const uint64_t> lut;
  std::span<const uint32_t> spec_lut;
  // Optional linear copies of the banks (pad_banks), for software: trace_ray then reads a cell
  // with one index instead of 8 bank addresses. The words, and so every result, are the same.
  // Used only when voxel_grid is set and, in leap frames, ds_grid too.
  const PaddedGrid* voxel_grid = nullptr;
  const PaddedGrid* ds_grid = nullptr;
};

struct RayResult {
  std::array<uint8_t, 4> rgba{0, 0, 0, 0};
  uint32_t iterations = 0;  // leaps + sample positions
  uint32_t samples = 0;     // classified samples
  uint32_t shaded = 0;      // non-transparent samples
  uint32_t leaps = 0;
  bool terminated = false;   // stopped by early termination
  bool hit = false;          // met a non-transparent sample
  uint32_t first_hit_t = 0;  // ray parameter of the first non-transparent sample, Q.8 steps
  bool operator==(const RayResult&) const = default;
};

// Branches on the frame flags once per ray (specialised loops), so disabled effects cost nothing.
RayResult trace_ray(const FrameRegs& regs, const DatapathConfig& cfg, const DeviceMemory& mem,
                    uint16_t px, uint16_t py);
RayResult trace_ray(const FrameRegs& regs, const DatapathConfig& cfg, const DeviceMemory& mem,
                    const RayState& ray);

}  // namespace leapcast::dp
