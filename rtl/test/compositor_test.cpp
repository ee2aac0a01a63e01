// leapcast_compositor against composite() and pixel_of() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_compositor.h"
#include "Vleapcast_compositor_leapcast_compositor.h"
#include "harness.hpp"
#include "leapcast/dp/composite.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_compositor_leapcast_compositor;
constexpr uint32_t kOne = 1u << hw::kAccFracBits;
constexpr int kAccBits = hw::kAccFracBits + 1;

// An accumulator that keeps the invariants r, g, b <= a <= 2^AF.
dp::Acc random_acc(Rng& rng) {
  dp::Acc acc;
  acc.a = uint32_t(rng.chance(4) ? rng.edgy_range(kOne - 300, kOne) : rng.edgy_range(0, kOne));
  acc.r = uint32_t(rng.edgy_range(0, acc.a));
  acc.g = uint32_t(rng.edgy_range(0, acc.a));
  acc.b = uint32_t(rng.edgy_range(0, acc.a));
  return acc;
}

dp::CompositeIn random_in(Rng& rng) {
  dp::CompositeIn in;
  in.acc = random_acc(rng);
  in.sample = {uint32_t(rng.edgy(16)), uint32_t(rng.edgy(16)), uint32_t(rng.edgy(16)),
               uint32_t(rng.edgy(16))};
  in.ert = rng.chance(2);
  in.ert_threshold =
      uint32_t(rng.chance(2) ? rng.edgy_range(kOne - 4096, kOne) : rng.edgy_range(0, kOne));
  return in;
}

std::vector<dp::CompositeIn> boundary_ins() {
  std::vector<dp::CompositeIn> v;
  for (uint32_t a : {0u, 1u, kOne / 2, kOne - 1, kOne}) {
    for (uint32_t sa : {0u, 1u, 0x8000u, 0xFFFFu}) {
      for (uint32_t thr : {0u, kOne - 1, kOne}) {
        dp::CompositeIn in;
        in.acc = {a, a, 0, a};
        in.sample = {0xFFFF, 0, 1, sa};
        in.ert = true;
        in.ert_threshold = thr;
        v.push_back(in);
        in.ert = false;
        v.push_back(in);
      }
    }
  }
  return v;
}

TEST(RtlCompositor, CompositeMatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_compositor> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_in(rng); },
      [](auto& m, const dp::CompositeIn& in) {
        const uint32_t acc[4] = {in.acc.r, in.acc.g, in.acc.b, in.acc.a};
        const uint32_t s[4] = {in.sample.r, in.sample.g, in.sample.b, in.sample.a};
        for (int ch = 0; ch < 4; ++ch) {
          put_el(m.acc_i, ch, kAccBits, acc[ch]);
          put_el(m.sample_i, ch, 16, s[ch]);
        }
        m.ert_i = in.ert;
        m.ert_threshold_i = in.ert_threshold;
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, const dp::CompositeIn& in) {
        const dp::CompositeOut ref = dp::composite(in, cfg);
        const dp::Acc got{
            uint32_t(get_el(m.acc_o, 0, kAccBits)), uint32_t(get_el(m.acc_o, 1, kAccBits)),
            uint32_t(get_el(m.acc_o, 2, kAccBits)), uint32_t(get_el(m.acc_o, 3, kAccBits))};
        if (got == ref.acc && bool(m.terminate_o) == ref.terminate) return std::string();
        std::ostringstream os;
        os << "acc " << in.acc.r << "," << in.acc.g << "," << in.acc.b << "," << in.acc.a
           << " sample " << in.sample.r << "," << in.sample.g << "," << in.sample.b << ","
           << in.sample.a << " ert " << in.ert << "@" << in.ert_threshold << ": rtl " << got.r
           << "," << got.g << "," << got.b << "," << got.a << " t" << int(m.terminate_o)
           << ", model " << ref.acc.r << "," << ref.acc.g << "," << ref.acc.b << "," << ref.acc.a
           << " t" << ref.terminate;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

TEST(RtlCompositor, PixelMatchesDatapath) {
  Rng rng(test_seed());
  std::vector<dp::Acc> edges;
  for (uint32_t v = 0; v < 512; ++v) edges.push_back({v, v * 128, v * 256, kOne - v});
  edges.push_back({kOne, kOne, kOne, kOne});
  edges.push_back({2 * kOne - 1, 0, kOne + 1, kOne - 1});
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_compositor> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::PIXEL_LAT,
      [&](uint64_t k) {
        if (k < edges.size()) return edges[k];
        return dp::Acc{uint32_t(rng.edgy(kAccBits)), uint32_t(rng.edgy(kAccBits)),
                       uint32_t(rng.edgy(kAccBits)), uint32_t(rng.edgy(kAccBits))};
      },
      [](auto& m, const dp::Acc& acc) {
        const uint32_t v[4] = {acc.r, acc.g, acc.b, acc.a};
        for (int ch = 0; ch < 4; ++ch) put_el(m.pix_acc_i, ch, kAccBits, v[ch]);
      },
      [](auto& m, bool v) { m.pix_valid_i = v; }, [](auto& m) { return m.pix_valid_o != 0; },
      [&](auto& m, const dp::Acc& acc) {
        const auto ref = dp::pixel_of(acc, cfg);
        std::ostringstream os;
        for (int ch = 0; ch < 4; ++ch) {
          const uint64_t p = get_el(m.pixel_o, ch, 8);
          if (p != ref[ch]) os << " ch" << ch << " rtl " << p << " model " << int(ref[ch]);
        }
        if (os.str().empty()) return std::string();
        return "acc " + std::to_string(acc.r) + "," + std::to_string(acc.g) + "," +
               std::to_string(acc.b) + "," + std::to_string(acc.a) + ":" + os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
