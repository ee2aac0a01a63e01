// leapcast_pipe_top, one sample per cycle with its three memories modelled here, against the
// chain of model/datapath functions that trace_ray() runs for one sample.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <vector>

#include "Vleapcast_pipe_top.h"
#include "Vleapcast_pipe_top_leapcast_pipe_top.h"
#include "harness.hpp"
#include "leapcast/dp/datapath.hpp"

namespace leapcast::rtl_test {
namespace {

using Top = Vleapcast_pipe_top_leapcast_pipe_top;
constexpr int kF = hw::kPosFracBits;
constexpr int kAccBits = hw::kAccFracBits + 1;
constexpr int kLightBits = hw::kLightFracBits + 2;
constexpr int kScaleBits = hw::kGradScaleFracBits + 1;
constexpr int kCosBits = hw::kShadeFracBits + 1;
constexpr int kSpecIndexBits = hw::kSpecLutLog2 + 1;
constexpr uint32_t kOne = 1u << hw::kAccFracBits;
// The memory latencies leapcast_pipe_top is verilated with (its parameter defaults).
constexpr int kVoxLatency = 1, kLutLatency = 1, kSpecLatency = 1;

uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct Memories {
  uint64_t salt = 0;
  std::vector<uint64_t> lut;
  std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1> spec{};
  // A 12-bit voxel for any bank word; every word is defined, so no volume needs to be stored.
  uint16_t voxel(int bank, uint32_t addr) const {
    return uint16_t(mix(salt ^ (uint64_t(bank) << 40) ^ addr) & 0xFFF);
  }
};

struct Frame {
  dp::Vec3i32 dims{0, 0, 0};
  dp::ShadeMode shade = dp::ShadeMode::kNone;
  dp::GradMode grad = dp::GradMode::kCentral;
  bool ert = false;
  uint32_t ert_threshold = kOne;
  dp::Vec3u32 grad_scale{kOne, kOne, kOne};
  uint32_t ka = 0, kd = 0, ks = 0;
};

struct Sample {
  dp::Vec3i32 pos{0, 0, 0};
  dp::Vec3i32 light{0, 0, 0};
  dp::Acc acc;
  std::array<uint32_t, 3> plus{0, 0, 0}, minus{0, 0, 0};
};

struct Expected {
  uint32_t value = 0;
  bool transparent = true;
  dp::Acc acc;
  bool terminate = false;
  std::array<uint8_t, 4> pixel{};
};

// The same sequence as trace_ray()'s sample step.
Expected reference(const Frame& f, const Memories& mem, const Sample& s) {
  const dp::DatapathConfig cfg;
  const dp::AddressOut addr = dp::sample_address({s.pos, f.dims}, cfg);
  std::array<uint16_t, 8> data{};
  for (int b = 0; b < 8; ++b) data[b] = addr.bank_valid[b] ? mem.voxel(b, addr.bank_addr[b]) : 0;
  const auto corners = dp::gather_corners(addr, data);
  Expected e;
  e.value = dp::trilinear({corners, addr.w, cfg.value_frac_bits}, cfg).value;
  const dp::ClassifyOut cl = dp::classify(mem.lut[dp::lut_index(e.value, cfg)], cfg);
  e.transparent = cl.transparent;
  e.acc = s.acc;
  if (!cl.transparent) {
    dp::Rgba colour = cl.rgba;
    if (f.shade != dp::ShadeMode::kNone) {
      const dp::Grad3 g = f.grad == dp::GradMode::kCell ? dp::gradient_cell({corners, addr.w}, cfg)
                                                        : dp::gradient_central({s.plus, s.minus});
      const dp::ShadeCosOut sc = dp::shade_cosine({g, f.grad_scale, s.light}, cfg);
      dp::ShadeIn si;
      si.mode = f.shade;
      si.rgba = colour;
      si.cos = sc.cos;
      si.spec_lo = mem.spec[sc.spec_index];
      si.spec_hi = mem.spec[std::min<uint32_t>(sc.spec_index + 1u, 1u << hw::kSpecLutLog2)];
      si.spec_frac = sc.spec_frac;
      si.ka = f.ka;
      si.kd = f.kd;
      si.ks = f.ks;
      colour = dp::shade(si, cfg);
    }
    const dp::CompositeOut co = dp::composite({s.acc, colour, f.ert, f.ert_threshold}, cfg);
    e.acc = co.acc;
    e.terminate = co.terminate;
  }
  e.pixel = dp::pixel_of(e.acc, cfg);
  return e;
}

Sample random_sample(Rng& rng, const Frame& f) {
  Sample s;
  for (int a = 0; a < 3; ++a) {
    // Strictly inside the support box (-1, n), as the ray loop samples, with the faces often.
    const int64_t lo = -(int64_t(1) << kF) + 1, hi = (int64_t(f.dims[a]) << kF) - 1;
    s.pos[a] = int32_t(rng.chance(8) ? (rng.chance(2) ? lo : hi) : rng.range(lo, hi));
  }
  double d[3], n = 0;
  for (double& x : d) {
    x = double(rng.range(-1000, 1000));
    n += x * x;
  }
  if (n == 0) d[0] = n = 1;
  for (int a = 0; a < 3; ++a) s.light[a] = int32_t(std::lround(d[a] / std::sqrt(n) * 65536));
  s.acc.a = uint32_t(rng.chance(4) ? rng.range(kOne - 64, kOne) : rng.range(0, kOne));
  s.acc.r = uint32_t(rng.range(0, s.acc.a));
  s.acc.g = uint32_t(rng.range(0, s.acc.a));
  s.acc.b = uint32_t(rng.range(0, s.acc.a));
  for (int a = 0; a < 3; ++a) {
    s.plus[a] = uint32_t(rng.range(0, 4095 << 8));
    s.minus[a] = uint32_t(rng.range(0, 4095 << 8));
  }
  return s;
}

void set_frame(Vleapcast_pipe_top& m, const Frame& f) {
  for (int a = 0; a < 3; ++a) {
    put_el(m.dims_i, a, hw::kDimBits, uint32_t(f.dims[a]));
    put_el(m.grad_scale_i, a, kScaleBits, f.grad_scale[a]);
  }
  m.shade_mode_i = uint8_t(f.shade);
  m.grad_mode_i = uint8_t(f.grad);
  m.ert_i = f.ert;
  m.ert_threshold_i = f.ert_threshold;
  m.ka_i = uint16_t(f.ka);
  m.kd_i = uint16_t(f.kd);
  m.ks_i = uint16_t(f.ks);
}

void set_sample(Vleapcast_pipe_top& m, const Sample& s) {
  const uint32_t acc[4] = {s.acc.r, s.acc.g, s.acc.b, s.acc.a};
  for (int a = 0; a < 3; ++a) {
    put_el(m.pos_i, a, 32, uint32_t(s.pos[a]));
    put_el(m.light_i, a, kLightBits, uint32_t(s.light[a]));
    put_el(m.plus_i, a, 32, s.plus[a]);
    put_el(m.minus_i, a, 32, s.minus[a]);
  }
  for (int ch = 0; ch < 4; ++ch) put_el(m.acc_i, ch, kAccBits, acc[ch]);
}

// Streams `count` samples of one frame, one per cycle, servicing the memories every cycle.
// Returns the number of samples whose outputs matched.
uint64_t run_frame(Sim<Vleapcast_pipe_top>& sim, Rng& rng, const Frame& f, const Memories& mem,
                   uint64_t count, uint64_t* opaque) {
  auto& top = sim.m();
  set_frame(top, f);
  std::deque<std::pair<uint64_t, std::array<uint16_t, 8>>> vox_due;
  std::deque<std::pair<uint64_t, uint64_t>> lut_due;
  std::deque<std::pair<uint64_t, std::array<uint32_t, 2>>> spec_due;
  std::deque<std::pair<uint64_t, Expected>> expected;
  uint64_t issued = 0, matched = 0, failures = 0;
  while (matched + failures < count) {
    const uint64_t now = sim.cycles();
    // Memory answers due in this cycle; when nothing is due the inputs carry noise.
    std::array<uint16_t, 8> vox{};
    for (auto& v : vox) v = uint16_t(rng.bits(16));
    if (!vox_due.empty() && vox_due.front().first == now) {
      vox = vox_due.front().second;
      vox_due.pop_front();
    }
    for (int b = 0; b < 8; ++b) put_el(top.bank_data_i, b, 16, vox[b]);
    top.lut_word_i = rng.bits(64);
    if (!lut_due.empty() && lut_due.front().first == now) {
      top.lut_word_i = lut_due.front().second;
      lut_due.pop_front();
    }
    std::array<uint32_t, 2> spec{uint32_t(rng.bits(kCosBits)), uint32_t(rng.bits(kCosBits))};
    if (!spec_due.empty() && spec_due.front().first == now) {
      spec = spec_due.front().second;
      spec_due.pop_front();
    }
    for (int i = 0; i < 2; ++i) put_el(top.spec_data_i, i, kCosBits, spec[i]);

    if (issued < count) {
      const Sample s = random_sample(rng, f);
      set_sample(top, s);
      top.valid_i = 1;
      expected.emplace_back(now, reference(f, mem, s));
      ++issued;
    } else {
      top.valid_i = 0;
    }
    sim.tick();
    const uint64_t cyc = sim.cycles();

    if (top.vox_req_o) {
      std::array<uint16_t, 8> d{};
      for (int b = 0; b < 8; ++b) {
        // A bank without a valid corner answers noise: the pipe must mask it.
        d[b] = ((top.bank_valid_o >> b) & 1)
                   ? mem.voxel(b, uint32_t(get_el(top.bank_addr_o, b, 32)))
                   : uint16_t(rng.bits(16));
      }
      vox_due.emplace_back(cyc + kVoxLatency, d);
    }
    if (top.lut_req_o) lut_due.emplace_back(cyc + kLutLatency, mem.lut[top.lut_addr_o]);
    if (top.spec_req_o) {
      const uint32_t lo = uint32_t(get_el(top.spec_addr_o, 0, kSpecIndexBits));
      const uint32_t hi = uint32_t(get_el(top.spec_addr_o, 1, kSpecIndexBits));
      EXPECT_EQ(hi, std::min<uint32_t>(lo + 1, 1u << hw::kSpecLutLog2));
      spec_due.emplace_back(cyc + kSpecLatency,
                            std::array<uint32_t, 2>{mem.spec[lo], mem.spec[hi]});
    }
    if (top.valid_o) {
      if (expected.empty()) {
        ADD_FAILURE() << "valid_o without a sample in flight";
        return matched;
      }
      const auto [start, e] = expected.front();
      expected.pop_front();
      EXPECT_EQ(cyc - start, uint64_t(Top::LATENCY));
      const dp::Acc got{
          uint32_t(get_el(top.acc_o, 0, kAccBits)), uint32_t(get_el(top.acc_o, 1, kAccBits)),
          uint32_t(get_el(top.acc_o, 2, kAccBits)), uint32_t(get_el(top.acc_o, 3, kAccBits))};
      std::array<uint8_t, 4> pixel{};
      for (int ch = 0; ch < 4; ++ch) pixel[ch] = uint8_t(get_el(top.pixel_o, ch, 8));
      if (top.value_o == e.value && bool(top.transparent_o) == e.transparent && got == e.acc &&
          bool(top.terminate_o) == e.terminate && pixel == e.pixel) {
        ++matched;
        if (!e.transparent) ++*opaque;
      } else {
        std::ostringstream os;
        os << "sample " << matched + failures << ": value " << top.value_o << "/" << e.value
           << " transparent " << int(top.transparent_o) << "/" << e.transparent << " acc " << got.r
           << "," << got.g << "," << got.b << "," << got.a << " / " << e.acc.r << "," << e.acc.g
           << "," << e.acc.b << "," << e.acc.a << " terminate " << int(top.terminate_o) << "/"
           << e.terminate;
        ADD_FAILURE() << os.str();
        if (++failures >= 10) return matched;
      }
    } else if (!expected.empty() && cyc - expected.front().first > uint64_t(Top::LATENCY)) {
      ADD_FAILURE() << "a sample never came out";
      return matched;
    }
  }
  return matched;
}

TEST(RtlPipeTop, SampleChainMatchesDatapath) {
  Rng rng(test_seed());
  Memories mem;
  mem.salt = rng.bits(64);
  mem.lut.resize(size_t(1) << hw::kLutEntriesLog2);
  for (auto& w : mem.lut) {
    w = rng.bits(64);
    if (rng.chance(3)) w &= ~(uint64_t(0xFFF) << 48);  // transparent entries
  }
  mem.spec = dp::make_spec_lut(20.0);

  Sim<Vleapcast_pipe_top> sim;
  const uint64_t per_frame = vector_count(2'000'000) / 50 + 1;
  uint64_t total = 0, opaque = 0;
  const dp::Vec3i32 dims[] = {{37, 20, 64}, {1, 1, 1}, {2, 3, 2}, {1024, 1024, 1024}};
  for (int shade = 0; shade < 3; ++shade) {
    for (int grad = 0; grad < 2; ++grad) {
      for (int ert = 0; ert < 2; ++ert) {
        Frame f;
        f.dims = dims[rng.range(0, 3)];
        f.shade = dp::ShadeMode(shade);
        f.grad = dp::GradMode(grad);
        f.ert = ert != 0;
        f.ert_threshold = uint32_t(rng.range(kOne - 4096, kOne));
        f.grad_scale = {kOne, uint32_t(rng.range(kOne / 4, kOne)), uint32_t(kOne / 2)};
        f.ka = 1229;  // 0.3, 0.6, 0.4 in Q4.12
        f.kd = 2458;
        f.ks = 1638;
        total += run_frame(sim, rng, f, mem, per_frame, &opaque);
      }
    }
  }
  EXPECT_EQ(total, 12 * per_frame);
  // The test is only meaningful if both kinds of sample occur.
  EXPECT_GT(opaque, total / 10);
  EXPECT_LT(opaque, total);
  std::printf("[ pipe_top ] %llu samples (%llu non-transparent), LATENCY %d cycles\n",
              static_cast<unsigned long long>(total), static_cast<unsigned long long>(opaque),
              int(Top::LATENCY));
}

}  // namespace
}  // namespace leapcast::rtl_test
