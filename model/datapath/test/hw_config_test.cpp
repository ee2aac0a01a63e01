// The generated C++ configuration equals the JSON it was generated from.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "leapcast/dp/registers.hpp"
#include "leapcast/hw/config.hpp"

namespace {

nlohmann::json load() {
  std::ifstream in(LEAPCAST_HW_JSON);
  EXPECT_TRUE(in.good()) << LEAPCAST_HW_JSON;
  return nlohmann::json::parse(in);
}

uint32_t hex(const nlohmann::json& v) {
  return uint32_t(std::stoul(v.get<std::string>(), nullptr, 0));
}

template <size_t N>
void expect_section(const nlohmann::json& section,
                    const std::array<leapcast::hw::NamedValue, N>& table) {
  ASSERT_EQ(section.size(), N);
  std::map<std::string, int> generated;
  for (const auto& nv : table) generated[nv.name] = nv.value;
  for (const auto& [key, entry] : section.items()) {
    ASSERT_TRUE(generated.count(key)) << key;
    EXPECT_EQ(generated[key], entry.at("value").template get<int>()) << key;
  }
}

TEST(HwConfig, FormatsAndDefaultsEqualTheJson) {
  const auto j = load();
  EXPECT_EQ(leapcast::hw::kConfigVersion, j.at("version").get<int>());
  expect_section(j.at("formats"), leapcast::hw::kFormats);
  expect_section(j.at("defaults"), leapcast::hw::kDefaults);
  expect_section(j.at("latencies"), leapcast::hw::kLatencies);
  EXPECT_EQ(leapcast::hw::kVoxelBits, j["formats"]["voxel_bits"]["value"].get<int>());
  EXPECT_EQ(leapcast::hw::kPosFracBits, j["formats"]["pos_frac_bits"]["value"].get<int>());
  EXPECT_EQ(leapcast::hw::kPipelines, j["defaults"]["pipelines"]["value"].get<int>());
  EXPECT_EQ(leapcast::hw::kBankCount, 8);
}

TEST(HwConfig, RegisterMapEqualsTheJsonAndHasNoOverlaps) {
  const auto j = load();
  const auto& regs = j.at("registers");
  ASSERT_EQ(regs.size(), leapcast::hw::kRegisters.size());
  std::map<uint32_t, std::string> by_offset;
  for (size_t i = 0; i < regs.size(); ++i) {
    const auto& r = regs[i];
    const auto& g = leapcast::hw::kRegisters[i];
    EXPECT_EQ(std::string(g.name), r.at("name").get<std::string>());
    EXPECT_EQ(g.offset, hex(r.at("offset")));
    EXPECT_EQ(g.reset, hex(r.at("reset")));
    EXPECT_EQ(g.width, r.at("width").get<uint32_t>());
    EXPECT_EQ(g.offset % 4, 0u) << g.name;
    EXPECT_TRUE(by_offset.emplace(g.offset, g.name).second) << g.name << " overlaps";
    uint32_t used = 0;
    for (const auto& f : r.value("fields", nlohmann::json::array())) {
      const uint32_t mask = ((1u << f.at("width").get<int>()) - 1) << f.at("lsb").get<int>();
      EXPECT_EQ(used & mask, 0u) << g.name << "." << f.at("name").get<std::string>();
      used |= mask;
    }
  }
  namespace reg = leapcast::hw::reg;
  EXPECT_EQ(reg::ID_RESET, 0x4C434153u);
  EXPECT_EQ(reg::FLAGS_LEAP_MASK, 0x18u);
  EXPECT_EQ(reg::FLAGS_ERT_EN_SHIFT, 5u);
}

TEST(HwConfig, EveryFrameRegisterWriteTargetsAWritableRegister) {
  std::map<uint32_t, leapcast::hw::Access> access;
  for (const auto& r : leapcast::hw::kRegisters) access[r.offset] = r.access;
  for (const auto& [off, value] : leapcast::dp::frame_register_writes({})) {
    ASSERT_TRUE(access.count(off)) << off;
    EXPECT_EQ(access[off], leapcast::hw::Access::kRW) << off;
  }
}

}  // namespace
