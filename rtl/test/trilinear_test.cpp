// leapcast_trilinear against trilinear() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_trilinear.h"
#include "Vleapcast_trilinear_leapcast_trilinear.h"
#include "harness.hpp"
#include "leapcast/dp/interpolate.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_trilinear_leapcast_trilinear;
constexpr int kW = hw::kWeightBits;

dp::TrilinearIn random_in(Rng& rng) {
  dp::TrilinearIn in;
  // Voxel values (12 bits) and distance words (16 bits); sometimes a flat cell.
  const int bits = rng.chance(2) ? hw::kVoxelBits : 16;
  const bool flat = rng.chance(16);
  const uint16_t flat_v = uint16_t(rng.edgy(bits));
  for (auto& c : in.corners) c = flat ? flat_v : uint16_t(rng.edgy(bits));
  for (auto& w : in.w) w = uint16_t(rng.edgy(kW));
  const int64_t pick = rng.range(0, 7);
  in.out_frac_bits = pick < 4 ? hw::kValueFracBits : pick < 6 ? 0 : int(rng.range(0, 3 * kW));
  return in;
}

std::vector<dp::TrilinearIn> boundary_ins() {
  std::vector<dp::TrilinearIn> v;
  const uint16_t values[] = {0, 1, 4095, 65535};
  const uint16_t weights[] = {0, 1, 511, 512, 1022, 1023};
  for (uint16_t lo : values) {
    for (uint16_t hi : values) {
      for (uint16_t w : weights) {
        for (int of : {0, hw::kValueFracBits, 3 * kW}) {
          dp::TrilinearIn in;
          for (int c = 0; c < 8; ++c) in.corners[c] = (c & 1) ? hi : lo;
          in.w = {w, w, w};
          in.out_frac_bits = of;
          v.push_back(in);
          for (int c = 0; c < 8; ++c) in.corners[c] = c == 7 ? hi : lo;
          v.push_back(in);
        }
      }
    }
  }
  return v;
}

TEST(RtlTrilinear, MatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_trilinear> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_in(rng); },
      [](auto& m, const dp::TrilinearIn& in) {
        for (int c = 0; c < 8; ++c) put_el(m.corners_i, c, 16, in.corners[c]);
        for (int a = 0; a < 3; ++a) put_el(m.w_i, a, kW, in.w[a]);
        m.out_frac_bits_i = uint8_t(in.out_frac_bits);
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, const dp::TrilinearIn& in) {
        const dp::TrilinearOut ref = dp::trilinear(in, cfg);
        if (m.value_o == ref.value) return std::string();
        std::ostringstream os;
        os << "corners";
        for (auto c : in.corners) os << " " << c;
        os << " w " << in.w[0] << "," << in.w[1] << "," << in.w[2] << " out_frac "
           << in.out_frac_bits << ": rtl " << m.value_o << ", model " << ref.value;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
