#include "leapcast/program/memories.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/shade.hpp"

namespace leapcast::program {

namespace {
void check_dims(const glm::ivec3& dims, const char* what) {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] > hw::kMaxDim) {
      throw InputError(std::string(what) + ": dimension " + std::to_string(dims[a]) + " on axis " +
                       "xyz"[a] + " exceeds the device limit of " + std::to_string(hw::kMaxDim) +
                       " voxels");
    }
  }
}
dp::Vec3i32 to_dims(const glm::ivec3& d) {
  return {d.x, d.y, d.z};
}
}  // namespace

BankedImage compile_volume(const Volume& volume) {
  volume.validate("volume");
  check_dims(volume.dims, "volume");
  std::vector<uint16_t> linear(volume.voxel_count());
  for (size_t i = 0; i < linear.size(); ++i) linear[i] = voxel12(volume.hu[i]);
  BankedImage img;
  img.dims = to_dims(volume.dims);
  img.banks = dp::split_banks(linear, img.dims);
  return img;
}

BankedImage compile_distance_field(const DistanceField& field) {
  check_dims(field.dims, "distance field");
  const size_t n = size_t(field.dims.x) * size_t(field.dims.y) * size_t(field.dims.z);
  if (field.ds_mm.size() != n) {
    throw InputError("distance field: expected " + std::to_string(n) + " values, have " +
                     std::to_string(field.ds_mm.size()));
  }
  constexpr double kScale = double(1 << hw::kDsFracBits);
  constexpr double kMax = double((1 << hw::kDsBits) - 1);
  std::vector<uint16_t> linear(n);
  for (size_t i = 0; i < n; ++i) {
    const double d = double(field.ds_mm[i]);
    // NaN and negatives count as wall: never leap there.
    linear[i] = d > 0.0 ? uint16_t(std::min(kMax, std::floor(d * kScale))) : 0;
  }
  BankedImage img;
  img.dims = to_dims(field.dims);
  img.banks = dp::split_banks(linear, img.dims);
  return img;
}

std::vector<uint64_t> compile_lut(const TransferFunction& tf, double step_mm,
                                  const dp::DatapathConfig& cfg) {
  cfg.validate();
  const auto baked = tf.bake(step_mm);
  const double cfull = double((1u << cfg.lut_color_bits) - 1);
  const double afull = double((1u << cfg.lut_alpha_bits) - 1);
  auto q = [](double x, double full) {
    return uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * full));
  };
  std::vector<uint64_t> lut(baked.size());
  for (size_t i = 0; i < baked.size(); ++i) {
    const auto& e = baked[i];
    lut[i] = dp::pack_lut_word(q(e[0], cfull), q(e[1], cfull), q(e[2], cfull), q(e[3], afull));
  }
  return lut;
}

std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1> compile_spec_lut(const Lighting& lighting) {
  lighting.validate();
  return dp::make_spec_lut(lighting.shininess);
}

dp::DeviceMemory device_memory(const BankedImage& voxels, const BankedImage* ds,
                               const std::vector<uint64_t>& lut,
                               const std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1>& spec) {
  dp::DeviceMemory m;
  for (int b = 0; b < 8; ++b) {
    m.voxel_banks[b] = voxels.banks[b];
    if (ds) m.ds_banks[b] = ds->banks[b];
  }
  m.lut = lut;
  m.spec_lut = spec;
  return m;
}

}  // namespace leapcast::program
