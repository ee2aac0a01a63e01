// Every bridge class against its model/datapath function, single and batched, plus the cycle
// accounting, the rejection of inputs the RTL cannot represent, and FST tracing.
#include "leapcast/rtl/units.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <tuple>
#include <vector>

namespace leapcast::rtl {
namespace {

constexpr int kF = hw::kPosFracBits;
constexpr uint32_t kOne = 1u << 16;
constexpr size_t kN = 20000;

uint64_t seed() {
  uint64_t s = std::random_device{}();
  if (const char* env = std::getenv("LEAPCAST_SEED")) s = std::strtoull(env, nullptr, 0);
  std::printf("[ seed     ] LEAPCAST_SEED=%llu\n", static_cast<unsigned long long>(s));
  return s;
}

// Checks a bridge class against the reference for kN random inputs: the first 64 one at a time
// through eval(), the rest in one eval_batch(). key() maps an output to something comparable.
template <class Bridge, class Gen, class Key, class Ref>
void check(Bridge& bridge, Gen gen, Key key, Ref ref) {
  std::vector<decltype(gen())> in(kN);
  for (auto& x : in) x = gen();
  for (size_t i = 0; i < 64; ++i) {
    const uint64_t before = bridge.cycles();
    ASSERT_EQ(key(bridge.eval(in[i])), key(ref(in[i]))) << "transaction " << i;
    EXPECT_EQ(bridge.cycles() - before, uint64_t(bridge.latency()));
  }
  const uint64_t before = bridge.cycles();
  const auto out = bridge.eval_batch(std::span(in).subspan(64));
  EXPECT_EQ(bridge.cycles() - before, kN - 64 + bridge.latency() - 1);
  ASSERT_EQ(out.size(), kN - 64);
  for (size_t i = 64; i < kN; ++i) {
    ASSERT_EQ(key(out[i - 64]), key(ref(in[i]))) << "transaction " << i;
  }
  EXPECT_EQ(bridge.transactions(), kN);
}

auto same_key = [](const auto& x) { return x; };

class RtlBridge : public ::testing::Test {
 protected:
  std::mt19937_64 rng{seed()};
  int64_t range(int64_t lo, int64_t hi) { return lo + int64_t(rng() % uint64_t(hi - lo + 1)); }
  const dp::DatapathConfig cfg{};
  dp::Acc acc() {
    dp::Acc a;
    a.a = uint32_t(range(0, kOne));
    a.r = uint32_t(range(0, a.a));
    a.g = uint32_t(range(0, a.a));
    a.b = uint32_t(range(0, a.a));
    return a;
  }
  dp::GradCellIn cell() {
    dp::GradCellIn in;
    for (auto& c : in.corners) c = uint16_t(range(0, 4095));
    for (auto& w : in.w) w = uint16_t(range(0, 1023));
    return in;
  }
};

TEST_F(RtlBridge, SkipUnitMatchesDatapath) {
  RtlSkipAddress addr;
  check(
      addr,
      [&] {
        dp::SkipAddressIn in;
        for (int a = 0; a < 3; ++a) {
          in.dims[a] = int32_t(range(1, 300));
          in.pos[a] = int32_t(range(-3 << kF, int64_t(in.dims[a] + 2) << kF));
        }
        return in;
      },
      [](const dp::SkipAddressOut& o) { return std::tuple(o.inside, o.bank, o.addr); },
      [&](const dp::SkipAddressIn& in) { return dp::skip_address(in, cfg); });
  RtlSkip skip;
  check(
      skip,
      [&] {
        return dp::SkipIn{dp::LeapMode(range(0, 2)), range(0, 7) != 0, uint16_t(rng()),
                          uint32_t(range(0, 70000)), uint32_t(rng())};
      },
      [](const dp::SkipOut& o) { return o.advance; },
      [](const dp::SkipIn& in) { return dp::skip(in); });
}

TEST_F(RtlBridge, SampleAddressMatchesDatapath) {
  RtlSampleAddress b;
  check(
      b,
      [&] {
        dp::AddressIn in;
        for (int a = 0; a < 3; ++a) {
          in.dims[a] = int32_t(range(1, 1024));
          in.pos[a] = int32_t(range(-(1 << kF) + 1, (int64_t(in.dims[a]) << kF) - 1));
        }
        return in;
      },
      [](const dp::AddressOut& o) {
        return std::tuple(o.base, o.w, o.parity, o.bank_addr, o.bank_valid);
      },
      [&](const dp::AddressIn& in) { return dp::sample_address(in, cfg); });
}

TEST_F(RtlBridge, TrilinearAndGradientMatchDatapath) {
  RtlTrilinear tri;
  check(
      tri,
      [&] {
        const dp::GradCellIn c = cell();
        return dp::TrilinearIn{c.corners, c.w, range(0, 1) ? hw::kValueFracBits : 0};
      },
      [](const dp::TrilinearOut& o) { return o.value; },
      [&](const dp::TrilinearIn& in) { return dp::trilinear(in, cfg); });
  RtlGradientCell gcell;
  check(
      gcell, [&] { return cell(); }, same_key,
      [&](const dp::GradCellIn& in) { return dp::gradient_cell(in, cfg); });
  RtlGradientCentral gcentral;
  check(
      gcentral,
      [&] {
        dp::GradCentralIn in;
        for (int a = 0; a < 3; ++a) {
          in.plus[a] = uint32_t(range(0, 4095 << 8));
          in.minus[a] = uint32_t(range(0, 4095 << 8));
        }
        return in;
      },
      same_key, [](const dp::GradCentralIn& in) { return dp::gradient_central(in); });
}

TEST_F(RtlBridge, ClassifierMatchesDatapath) {
  RtlLutIndex idx;
  check(
      idx, [&] { return uint32_t(range(0, 4097 << 8)); }, same_key,
      [&](uint32_t v) { return dp::lut_index(v, cfg); });
  RtlClassify cls;
  check(
      cls,
      [&] { return uint64_t(rng()) & (range(0, 3) ? ~uint64_t(0) : ~(uint64_t(0xFFF) << 48)); },
      [](const dp::ClassifyOut& o) { return std::pair(o.rgba, o.transparent); },
      [&](uint64_t w) { return dp::classify(w, cfg); });
}

TEST_F(RtlBridge, ShaderMatchesDatapath) {
  RtlShadeCosine cosine;
  check(
      cosine,
      [&] {
        dp::ShadeCosIn in;
        double d[3], n = 0;
        for (int a = 0; a < 3; ++a) {
          in.g[a] = int32_t(range(-(1 << 21) + 1, (1 << 21) - 1));
          in.grad_scale[a] = uint32_t(range(0, kOne));
          d[a] = double(range(-100, 100));
          n += d[a] * d[a];
        }
        n = n > 0 ? std::sqrt(n) : 1;
        for (int a = 0; a < 3; ++a) in.light[a] = int32_t(std::lround(d[a] / n * kOne));
        return in;
      },
      [](const dp::ShadeCosOut& o) { return std::tuple(o.cos, o.spec_index, o.spec_frac); },
      [&](const dp::ShadeCosIn& in) { return dp::shade_cosine(in, cfg); });
  RtlShade shade;
  check(
      shade,
      [&] {
        dp::ShadeIn in;
        in.mode = dp::ShadeMode(range(0, 2));
        in.rgba = {uint32_t(range(0, 65535)), uint32_t(range(0, 65535)), uint32_t(range(0, 65535)),
                   uint32_t(range(0, 65535))};
        in.cos = uint32_t(range(0, kOne));
        in.spec_lo = uint32_t(range(0, kOne));
        in.spec_hi = uint32_t(range(in.spec_lo, kOne));
        in.spec_frac = uint8_t(range(0, 63));
        in.ka = uint32_t(range(0, 4096));
        in.kd = uint32_t(range(0, 4096));
        in.ks = uint32_t(range(0, 4096));
        return in;
      },
      same_key, [&](const dp::ShadeIn& in) { return dp::shade(in, cfg); });
}

TEST_F(RtlBridge, CompositorMatchesDatapath) {
  RtlComposite comp;
  check(
      comp,
      [&] {
        return dp::CompositeIn{acc(),
                               {uint32_t(range(0, 65535)), uint32_t(range(0, 65535)),
                                uint32_t(range(0, 65535)), uint32_t(range(0, 65535))},
                               range(0, 1) != 0,
                               uint32_t(range(kOne - 4096, kOne))};
      },
      [](const dp::CompositeOut& o) { return std::pair(o.acc, o.terminate); },
      [&](const dp::CompositeIn& in) { return dp::composite(in, cfg); });
  RtlPixel pix;
  check(
      pix, [&] { return acc(); }, same_key,
      [&](const dp::Acc& in) { return dp::pixel_of(in, cfg); });
}

TEST(RtlBridgeInput, RejectsWhatTheRtlCannotRepresent) {
  dp::DatapathConfig narrow;
  narrow.weight_bits = 8;
  RtlTrilinear tri;
  EXPECT_THROW(tri.eval({}, narrow), std::invalid_argument);
  dp::TrilinearIn wide_w;
  wide_w.w = {1024, 0, 0};
  EXPECT_THROW(tri.eval(wide_w), std::invalid_argument);
  RtlSampleAddress addr;
  EXPECT_THROW(addr.eval({{0, 0, 0}, {2048, 1, 1}}), std::invalid_argument);
  RtlShadeCosine cosine;
  EXPECT_THROW(cosine.eval({{1 << 22, 0, 0}, {kOne, kOne, kOne}, {kOne, 0, 0}}),
               std::invalid_argument);
  RtlComposite comp;
  dp::CompositeIn broken;
  broken.acc = {2, 0, 0, 1};  // r > a
  EXPECT_THROW(comp.eval(broken), std::invalid_argument);
  EXPECT_EQ(comp.transactions(), 0u);
}

TEST(RtlBridgeTrace, WritesAnFstWaveform) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("leapcast_rtl_trace_" + std::to_string(::getpid()) + ".fst");
  {
    RtlTrilinear tri;
    tri.enable_trace(path.string());
    std::vector<dp::TrilinearIn> in(100);
    for (size_t i = 0; i < in.size(); ++i) in[i].corners.fill(uint16_t(i));
    const auto out = tri.eval_batch(in);
    EXPECT_EQ(out[99].value, 99u);  // a flat cell interpolates to its value (out_frac_bits 0)
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 100u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace leapcast::rtl
