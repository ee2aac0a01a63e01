// leapcast_gradient against gradient_central() and gradient_cell() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_gradient.h"
#include "Vleapcast_gradient_leapcast_gradient.h"
#include "harness.hpp"
#include "leapcast/dp/gradient.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_gradient_leapcast_gradient;
constexpr int kW = hw::kWeightBits;

// One transaction of either method; the unit computes both and returns the selected one.
struct GradIn {
  bool cell = false;
  dp::GradCentralIn central;
  dp::GradCellIn cell_in;
};

GradIn random_in(Rng& rng) {
  GradIn in;
  in.cell = rng.chance(2);
  const bool small = rng.chance(2);  // the values the trilinear unit actually produces
  for (int a = 0; a < 3; ++a) {
    in.central.plus[a] = uint32_t(small ? rng.edgy(20) : rng.edgy(32));
    in.central.minus[a] = uint32_t(small ? rng.edgy(20) : rng.edgy(32));
  }
  const int bits = rng.chance(2) ? hw::kVoxelBits : 16;
  for (auto& c : in.cell_in.corners) c = uint16_t(rng.edgy(bits));
  for (auto& w : in.cell_in.w) w = uint16_t(rng.edgy(kW));
  return in;
}

std::vector<GradIn> boundary_ins() {
  std::vector<GradIn> v;
  const uint16_t values[] = {0, 1, 4095, 65535};
  const uint16_t weights[] = {0, 1, 512, 1023};
  for (uint16_t lo : values) {
    for (uint16_t hi : values) {
      for (uint16_t w : weights) {
        for (int axis = 0; axis < 3; ++axis) {
          GradIn in;
          in.cell = true;
          for (int c = 0; c < 8; ++c) in.cell_in.corners[c] = ((c >> axis) & 1) ? hi : lo;
          in.cell_in.w = {w, uint16_t(1023 - w), w};
          v.push_back(in);
        }
        GradIn flat;  // zero gradient
        flat.cell = true;
        flat.cell_in.corners.fill(lo);
        flat.cell_in.w = {w, w, w};
        v.push_back(flat);
      }
      GradIn c;
      c.central.plus = {lo, hi, 0xFFFFFFFFu};
      c.central.minus = {hi, lo, 0};
      v.push_back(c);
    }
  }
  return v;
}

TEST(RtlGradient, CentralAndCellMatchDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_gradient> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_in(rng); },
      [](auto& m, const GradIn& in) {
        m.mode_i = in.cell;
        for (int a = 0; a < 3; ++a) {
          put_el(m.plus_i, a, 32, in.central.plus[a]);
          put_el(m.minus_i, a, 32, in.central.minus[a]);
          put_el(m.w_i, a, kW, in.cell_in.w[a]);
        }
        for (int c = 0; c < 8; ++c) put_el(m.corners_i, c, 16, in.cell_in.corners[c]);
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, const GradIn& in) {
        const dp::Grad3 ref =
            in.cell ? dp::gradient_cell(in.cell_in, cfg) : dp::gradient_central(in.central);
        std::ostringstream os;
        for (int a = 0; a < 3; ++a) {
          const int32_t g = int32_t(get_el(m.g_o, a, 32));
          if (g != ref[a]) os << " g[" << a << "] rtl " << g << " model " << ref[a];
        }
        if (os.str().empty()) return std::string();
        std::ostringstream head;
        head << (in.cell ? "cell corners" : "central");
        if (in.cell) {
          for (auto c : in.cell_in.corners) head << " " << c;
          head << " w " << in.cell_in.w[0] << "," << in.cell_in.w[1] << "," << in.cell_in.w[2];
        }
        return head.str() + ":" + os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
