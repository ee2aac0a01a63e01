// leapcast_shader against shade_cosine() and shade() of model/datapath.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "Vleapcast_shader.h"
#include "Vleapcast_shader_leapcast_shader.h"
#include "harness.hpp"
#include "leapcast/dp/shade.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_shader_leapcast_shader;
constexpr int kOne = 1 << 16;
constexpr int kGMax = (1 << 21) - 1;  // |g_a| < 2^21: the cell gradient of 12-bit voxels
constexpr int kScaleBits = hw::kGradScaleFracBits + 1;
constexpr int kLightBits = hw::kLightFracBits + 2;

dp::ShadeCosIn random_cos_in(Rng& rng) {
  dp::ShadeCosIn in;
  const int64_t gmax = rng.chance(3) ? kGMax : rng.chance(2) ? 4096 : 16;
  for (int a = 0; a < 3; ++a) {
    in.g[a] = rng.chance(6) ? 0 : int32_t(rng.edgy_range(-gmax, gmax));
    in.grad_scale[a] = uint32_t(rng.chance(4) ? kOne : rng.edgy_range(0, kOne));
  }
  if (rng.chance(2)) {  // a unit light vector, as ray set-up makes it
    double d[3], n = 0;
    for (double& x : d) {
      x = double(rng.range(-1000, 1000));
      n += x * x;
    }
    n = n > 0 ? std::sqrt(n) : 1;
    for (int a = 0; a < 3; ++a) in.light[a] = int32_t(std::lround(d[a] / n * kOne));
  } else {
    for (auto& l : in.light) l = int32_t(rng.edgy_range(-kOne, kOne));
  }
  return in;
}

std::vector<dp::ShadeCosIn> boundary_cos_ins() {
  std::vector<dp::ShadeCosIn> v;
  const dp::Vec3u32 unit_scale{uint32_t(kOne), uint32_t(kOne), uint32_t(kOne)};
  v.push_back({{0, 0, 0}, unit_scale, {kOne, 0, 0}});                    // zero gradient: lit
  v.push_back({{100, 0, 0}, unit_scale, {0, kOne, 0}});                  // cos = 0
  v.push_back({{100, 0, 0}, unit_scale, {kOne, 0, 0}});                  // cos = 1
  v.push_back({{-100, 0, 0}, unit_scale, {kOne, 0, 0}});                 // |cos| = 1
  v.push_back({{kGMax, kGMax, kGMax}, unit_scale, {kOne, kOne, kOne}});  // saturated
  v.push_back({{-kGMax, kGMax, -kGMax}, unit_scale, {-kOne, kOne, -kOne}});
  v.push_back({{1, 1, 1}, {0, 0, 0}, {kOne, 0, 0}});  // scale 0: n = 0
  v.push_back({{1, 0, 0}, {1, 0, 0}, {kOne, 0, 0}});  // truncates to 0
  v.push_back({{kGMax, 0, 0}, {1, 0, 0}, {kOne, 0, 0}});
  for (int32_t g = -3; g <= 3; ++g) {
    for (int32_t l = -1; l <= 1; ++l) v.push_back({{g, 1, -1}, unit_scale, {l * kOne, 0, kOne}});
  }
  return v;
}

TEST(RtlShader, CosineMatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_cos_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_shader> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::COS_LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_cos_in(rng); },
      [](auto& m, const dp::ShadeCosIn& in) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.g_i, a, 32, uint32_t(in.g[a]));
          put_el(m.grad_scale_i, a, kScaleBits, in.grad_scale[a]);
          put_el(m.light_i, a, kLightBits, uint32_t(in.light[a]));
        }
      },
      [](auto& m, bool v) { m.cos_valid_i = v; }, [](auto& m) { return m.cos_valid_o != 0; },
      [&](auto& m, const dp::ShadeCosIn& in) {
        const dp::ShadeCosOut ref = dp::shade_cosine(in, cfg);
        if (m.cos_o == ref.cos && m.spec_index_o == ref.spec_index &&
            m.spec_frac_o == ref.spec_frac) {
          return std::string();
        }
        std::ostringstream os;
        os << "g " << in.g[0] << "," << in.g[1] << "," << in.g[2] << " scale " << in.grad_scale[0]
           << "," << in.grad_scale[1] << "," << in.grad_scale[2] << " light " << in.light[0] << ","
           << in.light[1] << "," << in.light[2] << ": rtl cos/idx/frac " << m.cos_o << "/"
           << m.spec_index_o << "/" << int(m.spec_frac_o) << ", model " << ref.cos << "/"
           << ref.spec_index << "/" << int(ref.spec_frac);
        return os.str();
      });
  EXPECT_EQ(done, n);
}

dp::ShadeIn random_shade_in(Rng& rng) {
  dp::ShadeIn in;
  in.mode = dp::ShadeMode(rng.range(0, 3));  // 3 is reserved; the model treats it as diffuse
  in.rgba = {uint32_t(rng.edgy(16)), uint32_t(rng.edgy(16)), uint32_t(rng.edgy(16)),
             uint32_t(rng.edgy(16))};
  in.cos = uint32_t(rng.chance(8) ? rng.edgy(17) : rng.edgy_range(0, kOne));
  in.spec_lo = uint32_t(rng.chance(8) ? rng.edgy(17) : rng.edgy_range(0, kOne));
  in.spec_hi =
      uint32_t(rng.chance(2) && in.spec_lo <= uint32_t(kOne) ? rng.edgy_range(in.spec_lo, kOne)
                                                             : rng.edgy(17));
  in.spec_frac = uint8_t(rng.edgy(hw::kShadeFracBits - hw::kSpecLutLog2));
  const int coef_bits = rng.chance(2) ? 13 : 16;  // Q4.12: usually <= 1.0
  in.ka = uint32_t(rng.edgy(coef_bits));
  in.kd = uint32_t(rng.edgy(coef_bits));
  in.ks = uint32_t(rng.edgy(coef_bits));
  return in;
}

std::vector<dp::ShadeIn> boundary_shade_ins() {
  std::vector<dp::ShadeIn> v;
  for (int mode = 0; mode < 3; ++mode) {
    for (uint32_t cos : {0u, 1u, 32768u, 65535u, 65536u}) {
      for (uint32_t c : {0u, 1u, 65535u}) {
        for (uint32_t k : {0u, 4096u, 65535u}) {
          dp::ShadeIn in;
          in.mode = dp::ShadeMode(mode);
          in.rgba = {c, c, c, c};
          in.cos = cos;
          in.spec_lo = 0;
          in.spec_hi = 65536;
          in.spec_frac = 63;
          in.ka = k;
          in.kd = k;
          in.ks = k;
          v.push_back(in);
          in.spec_lo = 65536;
          in.spec_hi = 0;
          in.spec_frac = 1;
          v.push_back(in);
        }
      }
    }
  }
  return v;
}

TEST(RtlShader, ShadeMatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_shade_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_shader> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_shade_in(rng); },
      [](auto& m, const dp::ShadeIn& in) {
        m.mode_i = uint8_t(in.mode);
        put_el(m.rgba_i, 0, 16, in.rgba.r);
        put_el(m.rgba_i, 1, 16, in.rgba.g);
        put_el(m.rgba_i, 2, 16, in.rgba.b);
        put_el(m.rgba_i, 3, 16, in.rgba.a);
        m.cos_i = in.cos;
        m.spec_lo_i = in.spec_lo;
        m.spec_hi_i = in.spec_hi;
        m.spec_frac_i = in.spec_frac;
        m.ka_i = uint16_t(in.ka);
        m.kd_i = uint16_t(in.kd);
        m.ks_i = uint16_t(in.ks);
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, const dp::ShadeIn& in) {
        const dp::Rgba ref = dp::shade(in, cfg);
        const dp::Rgba got{uint32_t(get_el(m.rgba_o, 0, 16)), uint32_t(get_el(m.rgba_o, 1, 16)),
                           uint32_t(get_el(m.rgba_o, 2, 16)), uint32_t(get_el(m.rgba_o, 3, 16))};
        if (got == ref) return std::string();
        std::ostringstream os;
        os << "mode " << int(in.mode) << " rgba " << in.rgba.r << "," << in.rgba.g << ","
           << in.rgba.b << "," << in.rgba.a << " cos " << in.cos << " spec " << in.spec_lo << ".."
           << in.spec_hi << "@" << int(in.spec_frac) << " k " << in.ka << "," << in.kd << ","
           << in.ks << ": rtl " << got.r << "," << got.g << "," << got.b << "," << got.a
           << ", model " << ref.r << "," << ref.g << "," << ref.b << "," << ref.a;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
