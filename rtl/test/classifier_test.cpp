// leapcast_classifier against lut_index() and classify() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_classifier.h"
#include "Vleapcast_classifier_leapcast_classifier.h"
#include "harness.hpp"
#include "leapcast/dp/classify.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_classifier_leapcast_classifier;
constexpr int kVf = hw::kValueFracBits;

TEST(RtlClassifier, LutIndexMatchesDatapath) {
  Rng rng(test_seed());
  std::vector<uint32_t> edges;
  for (int64_t centre :
       {int64_t(0), int64_t(4095) << kVf, int64_t(4096) << kVf, int64_t(1) << 31}) {
    for (int64_t d = -(1 << kVf); d <= (1 << kVf); ++d) {  // every rounding edge around them
      const int64_t v = centre + d;
      if (v >= 0 && v <= UINT32_MAX) edges.push_back(uint32_t(v));
    }
  }
  edges.push_back(UINT32_MAX);
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_classifier> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::IDX_LATENCY,
      [&](uint64_t k) {
        if (k < edges.size()) return edges[k];
        return uint32_t(rng.chance(4) ? rng.edgy(32) : rng.edgy(hw::kVoxelBits + kVf + 1));
      },
      [](auto& m, uint32_t v) { m.value_i = v; }, [](auto& m, bool v) { m.idx_valid_i = v; },
      [](auto& m) { return m.idx_valid_o != 0; },
      [&](auto& m, uint32_t v) {
        const uint16_t ref = dp::lut_index(v, cfg);
        if (m.lut_index_o == ref) return std::string();
        return "value " + std::to_string(v) + ": rtl " + std::to_string(m.lut_index_o) +
               ", model " + std::to_string(ref);
      });
  EXPECT_EQ(done, n);
}

TEST(RtlClassifier, ClassifyMatchesDatapath) {
  Rng rng(test_seed());
  std::vector<uint64_t> edges = {0, ~uint64_t(0)};
  for (uint32_t a : {0u, 1u, 0x800u, 0xFFFu, 0x1000u, 0xFFFFu}) {
    for (uint32_t c : {0u, 1u, 0x80u, 0xFFu, 0x100u, 0xFFFFu}) {
      edges.push_back(dp::pack_lut_word(c, c, c, a));
      edges.push_back(dp::pack_lut_word(c, 0, 0xFF, a));
    }
  }
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_classifier> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) {
        if (k < edges.size()) return edges[k];
        uint64_t w = rng.bits(64);
        if (rng.chance(4)) w &= ~(uint64_t(0xFFF) << 48);  // transparent
        return w;
      },
      [](auto& m, uint64_t w) { m.lut_word_i = w; }, [](auto& m, bool v) { m.valid_i = v; },
      [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, uint64_t w) {
        const dp::ClassifyOut ref = dp::classify(w, cfg);
        const uint32_t got[4] = {
            uint32_t(get_el(m.rgba_o, 0, 16)), uint32_t(get_el(m.rgba_o, 1, 16)),
            uint32_t(get_el(m.rgba_o, 2, 16)), uint32_t(get_el(m.rgba_o, 3, 16))};
        if (got[0] == ref.rgba.r && got[1] == ref.rgba.g && got[2] == ref.rgba.b &&
            got[3] == ref.rgba.a && bool(m.transparent_o) == ref.transparent) {
          return std::string();
        }
        std::ostringstream os;
        os << std::hex << "word 0x" << w << ": rtl " << got[0] << " " << got[1] << " " << got[2]
           << " " << got[3] << " t" << int(m.transparent_o) << ", model " << ref.rgba.r << " "
           << ref.rgba.g << " " << ref.rgba.b << " " << ref.rgba.a << " t" << ref.transparent;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
