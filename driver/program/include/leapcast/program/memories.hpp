// Device memory images: what the driver DMAs into the accelerator (and what `exact` reads).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"
#include "leapcast/dp/trace.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/lighting.hpp"
#include "leapcast/transfer_function.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::program {

// A volume-shaped memory split into the 8 parity banks (see leapcast/dp/address.hpp).
struct BankedImage {
  dp::Vec3i32 dims{0, 0, 0};
  std::array<std::vector<uint16_t>, 8> banks;
};

// 12-bit voxels, voxel12(HU). Throws InputError if a dimension exceeds the device limit.
BankedImage compile_volume(const Volume& volume);
// Ds in mm as unsigned Q10.6, floor(ds * 64) saturated at 65535, so it never overestimates.
BankedImage compile_distance_field(const DistanceField& field);
// The TF baked for the step (TransferFunction::bake) and quantised: each channel
// round(x * (2^bits - 1)), opacity 0 exactly where the float table is 0.
std::vector<uint64_t> compile_lut(const TransferFunction& tf, double step_mm,
                                  const dp::DatapathConfig& cfg);
// c^shininess table for the shading unit. Throws InputError for a negative or non-finite
// shininess.
std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1> compile_spec_lut(const Lighting& lighting);

// Views of the images as the datapath's memories (ds may be null for pure frames).
dp::DeviceMemory device_memory(const BankedImage& voxels, const BankedImage* ds,
                               const std::vector<uint64_t>& lut,
                               const std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1>& spec);

}  // namespace leapcast::program
