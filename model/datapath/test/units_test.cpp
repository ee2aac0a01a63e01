// Boundary values and randomised invariants of each datapath unit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "leapcast/dp/datapath.hpp"

namespace leapcast::dp {
namespace {

std::mt19937_64 seeded(const char* what) {
  const uint64_t seed = std::random_device{}();
  std::printf("%s seed %llu\n", what, static_cast<unsigned long long>(seed));
  return std::mt19937_64(seed);
}

TEST(Fixed, DivisionsMatchRealArithmetic) {
  auto rng = seeded("Fixed.Divisions");
  std::uniform_int_distribution<int64_t> num(-(int64_t(1) << 50), int64_t(1) << 50);
  std::uniform_int_distribution<int64_t> den(1, int64_t(1) << 30);
  for (int n = 0; n < 200000; ++n) {
    const int64_t a = num(rng), b = den(rng);
    const long double q = static_cast<long double>(a) / static_cast<long double>(b);
    EXPECT_EQ(floor_div(a, b), static_cast<int64_t>(std::floor(q))) << a << "/" << b;
    EXPECT_EQ(ceil_div(a, b), static_cast<int64_t>(std::ceil(q))) << a << "/" << b;
    EXPECT_EQ(div_round(a, b), -div_round(-a, b));
    EXPECT_LE(std::fabs(static_cast<long double>(div_round(a, b)) - q), 0.5L);
  }
  EXPECT_EQ(floor_div(-1, 2), -1);
  EXPECT_EQ(ceil_div(1, 2), 1);
  EXPECT_EQ(div_round(1, 2), 1);
  EXPECT_EQ(div_round(-1, 2), -1);
  EXPECT_EQ(floor_shift(-1, 16), -1);
  EXPECT_EQ(trunc_shift(-1, 16), 0);
}

TEST(Fixed, IsqrtIsExactFloor) {
  EXPECT_EQ(isqrt64(0), 0u);
  EXPECT_EQ(isqrt64(1), 1u);
  EXPECT_EQ(isqrt64(3), 1u);
  EXPECT_EQ(isqrt64(4), 2u);
  EXPECT_EQ(isqrt64(~uint64_t(0)), 0xFFFFFFFFu);
  auto rng = seeded("Fixed.Isqrt");
  for (int n = 0; n < 200000; ++n) {
    const uint64_t x = rng() >> (rng() % 64);
    const uint64_t r = isqrt64(x);
    EXPECT_LE(r * r, x);
    const unsigned __int128 r1 = static_cast<unsigned __int128>(r + 1);
    EXPECT_GT(r1 * r1, static_cast<unsigned __int128>(x));
    ASSERT_EQ(r, isqrt64_bitserial(x)) << x;
  }
  // Perfect squares and their neighbours, where a rounded double root is most often off by one.
  for (uint64_t k : {uint64_t(1), uint64_t(3), uint64_t(0xFFFF), uint64_t(0x10000),
                     uint64_t(0xB504F333), uint64_t(0xFFFFFFFE), uint64_t(0xFFFFFFFF)}) {
    for (uint64_t x : {k * k - 1, k * k, k * k + 1, k * k + 2 * k, k * k + 2 * k + 1}) {
      if (x > k * k + 2 * k && k == 0xFFFFFFFF) continue;  // (k + 1)^2 overflows
      ASSERT_EQ(isqrt64(x), isqrt64_bitserial(x)) << x;
    }
  }
  for (int n = 0; n < 200000; ++n) {
    const uint64_t k = rng() >> 32;
    const uint64_t x = k * k + (rng() % 3) - 1;
    ASSERT_EQ(isqrt64(x), isqrt64_bitserial(x)) << x;
  }
}

TEST(Fixed, ReplicationKeepsZeroAndFullScaleAndOrder) {
  for (int from = 1; from <= 16; ++from) {
    for (int to : {8, 12, 16, 20, 24}) {
      const uint32_t full = (1u << from) - 1;
      EXPECT_EQ(replicate_bits(0, from, to), 0u);
      if (from <= to) {
        EXPECT_EQ(replicate_bits(full, from, to), (1u << to) - 1);
      }
      uint32_t prev = 0;
      for (uint32_t x = 0; x <= full; x += 1 + full / 97) {
        const uint32_t y = replicate_bits(x, from, to);
        EXPECT_GE(y, prev);
        prev = y;
      }
    }
  }
  EXPECT_EQ(replicate_bits(0xAB, 8, 16), 0xABABu);
}

TEST(Config, DefaultsComeFromTheGeneratedHeaderAndValidate) {
  DatapathConfig c;
  EXPECT_EQ(c.pos_frac_bits, hw::kPosFracBits);
  EXPECT_EQ(c.weight_bits, hw::kWeightBits);
  EXPECT_EQ(c.acc_frac_bits, hw::kAccFracBits);
  EXPECT_NO_THROW(c.validate());
  c.weight_bits = c.pos_frac_bits + 1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.acc_frac_bits = 30;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// A frame looking along a given world direction with spacing 1: dir_base = direction, no spread.
RaySetupIn axis_ray(Vec3i32 eye_q16, std::array<double, 3> dir, Vec3i32 dims, double step) {
  RaySetupIn in;
  in.img_w = 1;
  in.img_h = 1;
  in.dims = dims;
  in.eye = eye_q16;
  for (int a = 0; a < 3; ++a) {
    in.dir_base[a] = static_cast<int32_t>(std::lround(dir[a] * 0.5 * (1 << 30)));
    in.step_idx[a] = static_cast<uint32_t>(std::lround(step * (1 << 24)));
  }
  return in;
}

bool inside_box(const Vec3i32& p, const Vec3i32& dims, int f) {
  for (int a = 0; a < 3; ++a) {
    if (!(p[a] > -(1 << f) && p[a] < dims[a] * (1 << f))) return false;
  }
  return true;
}

TEST(RaySetup, AxisAlignedRayHasZeroIncrementsAndExactRange) {
  const DatapathConfig cfg;
  // Eye on a voxel corner at (2, 3, -5) looking along +z through a 8x8x8 volume, step 0.5 voxel.
  const RaySetupIn in = axis_ray({2 << 16, 3 << 16, -5 << 16}, {0, 0, 1}, {8, 8, 8}, 0.5);
  const RayState r = ray_setup(in, cfg);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.inc[0], 0);
  EXPECT_EQ(r.inc[1], 0);
  EXPECT_EQ(r.inc[2], 1 << 23);
  EXPECT_EQ(r.light[2], 65536);
  // z = -5 + i/2 strictly inside (-1, 8): i from 9 (z = -0.5) to 25 (z = 7.5).
  EXPECT_EQ(r.i_begin, 9u);
  EXPECT_EQ(r.i_end, 25u);
  // Looking along -z from outside misses the box.
  EXPECT_FALSE(
      ray_setup(axis_ray({2 << 16, 3 << 16, -5 << 16}, {0, 0, -1}, {8, 8, 8}, 0.5), cfg).valid);
  // An eye exactly on the support boundary x = -1 with a zero x component never enters.
  EXPECT_FALSE(
      ray_setup(axis_ray({-1 << 16, 3 << 16, 2 << 16}, {0, 0, 1}, {8, 8, 8}, 0.5), cfg).valid);
}

TEST(RaySetup, RandomRaysClipExactlyToTheSupportBox) {
  auto rng = seeded("RaySetup.Clip");
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int f : {8, 16, 20}) {
    DatapathConfig cfg;
    cfg.pos_frac_bits = f;
    cfg.weight_bits = 8;
    for (int n = 0; n < 3000; ++n) {
      const Vec3i32 dims{1 + int(rng() % 40), 1 + int(rng() % 40), 1 + int(rng() % 40)};
      std::array<double, 3> dir{u(rng), u(rng), u(rng)};
      if (n % 7 == 0) dir[rng() % 3] = 0.0;  // axis-parallel planes
      if (n % 11 == 0) dir = {0, 0, 0}, dir[rng() % 3] = 1.0;
      Vec3i32 eye;
      for (int a = 0; a < 3; ++a) eye[a] = int32_t((u(rng) * 60.0 + 20.0) * 65536.0);
      if (n % 5 == 0) eye[rng() % 3] = -(1 << 16);  // on the support boundary
      const double step = 0.05 + 2.0 * (u(rng) + 1.0);
      const RaySetupIn in = axis_ray(eye, dir, dims, step);
      const RayState r = ray_setup(in, cfg);
      double len = 0;
      for (int a = 0; a < 3; ++a) len += double(r.light[a]) * r.light[a];
      if (dir[0] != 0 || dir[1] != 0 || dir[2] != 0) {
        EXPECT_NEAR(std::sqrt(len), 65536.0, 2.0);
      }
      auto pos = [&](int64_t i) { return position_at({r.origin, r.inc, uint32_t(i << 8)}, cfg); };
      if (!r.valid) {
        // Brute force over the indices whose positions are representable (|pos| < 2^(31-F)).
        int64_t max_inc = 1;
        for (int a = 0; a < 3; ++a) max_inc = std::max<int64_t>(max_inc, std::abs(r.inc[a]));
        const int64_t reach = std::min<int64_t>(4000, (int64_t(1000) << 24) / max_inc);
        for (int64_t i = 0; i < reach; ++i) ASSERT_FALSE(inside_box(pos(i), dims, f)) << i;
        continue;
      }
      ASSERT_LE(r.i_begin, r.i_end);
      EXPECT_TRUE(inside_box(pos(r.i_begin), dims, f));
      EXPECT_TRUE(inside_box(pos(r.i_end), dims, f));
      if (r.i_begin > 0) {
        EXPECT_FALSE(inside_box(pos(r.i_begin - 1), dims, f));
      }
      EXPECT_FALSE(inside_box(pos(int64_t(r.i_end) + 1), dims, f));
      for (int64_t i = r.i_begin; i <= r.i_end; i += 1 + (r.i_end - r.i_begin) / 16) {
        EXPECT_TRUE(inside_box(pos(i), dims, f));
      }
    }
  }
}

TEST(Position, MatchesWideReference) {
  auto rng = seeded("Position");
  const DatapathConfig cfg;
  for (int n = 0; n < 100000; ++n) {
    PositionIn in;
    for (int a = 0; a < 3; ++a) {
      in.origin[a] = int64_t(int32_t(rng())) << 8;
      in.inc[a] = int32_t(rng()) >> (rng() % 24);
    }
    in.t = uint32_t(rng() >> 40);
    const Vec3i32 p = position_at(in, cfg);
    for (int a = 0; a < 3; ++a) {
      const __int128 x =
          static_cast<__int128>(in.origin[a]) * 256 + static_cast<__int128>(in.t) * in.inc[a];
      __int128 q = x >> 16;  // arithmetic shift: floor
      if (q >= INT32_MIN && q <= INT32_MAX) {
        EXPECT_EQ(p[a], int32_t(q));
      }
    }
  }
}

TEST(Address, CornersLandInDistinctBanksAndWeightsAreTheTopFractionBits) {
  const DatapathConfig cfg;  // F = 16, W = 10
  const Vec3i32 dims{5, 6, 7};
  auto rng = seeded("Address");
  for (int n = 0; n < 20000; ++n) {
    AddressIn in;
    in.dims = dims;
    for (int a = 0; a < 3; ++a) in.pos[a] = int32_t(rng() % ((dims[a] + 1) << 16)) - (1 << 16) + 1;
    const AddressOut out = sample_address(in, cfg);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(out.base[a], in.pos[a] >> 16);
      EXPECT_EQ(out.w[a], (in.pos[a] & 0xFFFF) >> 6);
    }
    std::array<uint16_t, 8> banks{};
    for (int b = 0; b < 8; ++b) banks[b] = uint16_t(100 + b);
    const auto corners = gather_corners(out, banks);
    for (int c = 0; c < 8; ++c) {
      const int x = out.base[0] + (c & 1), y = out.base[1] + ((c >> 1) & 1),
                z = out.base[2] + ((c >> 2) & 1);
      const bool in_vol = x >= 0 && y >= 0 && z >= 0 && x < dims[0] && y < dims[1] && z < dims[2];
      const uint8_t bank = bank_of(x, y, z);
      EXPECT_EQ(bank, c ^ out.parity);
      EXPECT_EQ(out.bank_valid[bank], in_vol);
      EXPECT_EQ(corners[c], in_vol ? 100 + bank : 0);
      if (in_vol) {
        EXPECT_EQ(out.bank_addr[bank], bank_address(x, y, z, dims));
      }
    }
  }
  // Weights 0 on a voxel centre and all ones just below the next one.
  const AddressOut at = sample_address({{3 << 16, 0, 0}, dims}, cfg);
  EXPECT_EQ(at.w[0], 0);
  const AddressOut below = sample_address({{(4 << 16) - 1, 0, 0}, dims}, cfg);
  EXPECT_EQ(below.w[0], (1 << cfg.weight_bits) - 1);
  EXPECT_EQ(below.base[0], 3);
}

TEST(Address, SplitBanksRoundTrips) {
  const Vec3i32 dims{3, 4, 5};
  std::vector<uint16_t> lin(60);
  for (size_t i = 0; i < lin.size(); ++i) lin[i] = uint16_t(i + 1);
  const auto banks = split_banks(lin, dims);
  for (int z = 0; z < 5; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 3; ++x)
        EXPECT_EQ(banks[bank_of(x, y, z)][bank_address(x, y, z, dims)], lin[(z * 4 + y) * 3 + x]);
  EXPECT_EQ(bank_words(dims), 2u * 2u * 3u);
}

TEST(Trilinear, StaysWithinTheCornersAndHitsThemExactly) {
  auto rng = seeded("Trilinear");
  for (int wbits : {1, 8, 10, 12}) {
    DatapathConfig cfg;
    cfg.weight_bits = wbits;
    for (int n = 0; n < 50000; ++n) {
      TrilinearIn in;
      uint32_t lo = 65535, hi = 0;
      for (auto& c : in.corners) {
        c = uint16_t(rng() % 4096);
        lo = std::min<uint32_t>(lo, c);
        hi = std::max<uint32_t>(hi, c);
      }
      for (auto& w : in.w) w = uint16_t(rng() % (1u << wbits));
      in.out_frac_bits = 8;
      const uint32_t v = trilinear(in, cfg).value;
      EXPECT_GE(v, lo << 8);
      EXPECT_LE(v, hi << 8);
      // Reference in double.
      double ref = 0;
      for (int c = 0; c < 8; ++c) {
        double w = 1;
        for (int a = 0; a < 3; ++a) {
          const double t = in.w[a] / double(1u << wbits);
          w *= ((c >> a) & 1) ? t : 1 - t;
        }
        ref += w * in.corners[c];
      }
      EXPECT_NEAR(v / 256.0, ref, 0.5 / 256.0 + 1e-9);
    }
    TrilinearIn zero;
    for (int c = 0; c < 8; ++c) zero.corners[c] = uint16_t(4095 - c);
    zero.out_frac_bits = 8;
    EXPECT_EQ(trilinear(zero, cfg).value, 4095u << 8);
  }
  // 16-bit corners (distance words) at full scale with out_frac 0.
  TrilinearIn ds;
  ds.corners.fill(65535);
  ds.w = {1023, 1023, 1023};
  EXPECT_EQ(trilinear(ds, DatapathConfig{}).value, 65535u);
}

TEST(Skip, NeverOvershootsAndRespectsTheMargin) {
  auto rng = seeded("Skip");
  for (int n = 0; n < 200000; ++n) {
    SkipIn in;
    in.mode = LeapMode::kLossless;
    in.ds_valid = true;
    in.ds = uint16_t(rng());
    in.margin = uint32_t(rng() % 4096);
    const double step_mm = 0.01 + (rng() % 100000) / 10000.0;
    in.inv_step = uint32_t(std::floor(65536.0 / step_mm));
    const uint32_t k = skip(in).advance;
    const double room = (double(in.ds) - double(in.margin)) / 64.0;
    if (in.ds <= in.margin) {
      EXPECT_EQ(k, 0u);
    } else {
      EXPECT_LE(double(k) * step_mm, room + 1e-9);
      // ...and loses at most one step to the floors.
      EXPECT_GE(double(k + 2) * step_mm, room * (1.0 - 1e-4));
    }
    in.ds_valid = false;
    EXPECT_EQ(skip(in).advance, 0u);
  }
  SkipIn max{LeapMode::kLossless, true, 65535, 0, 0xFFFFFFFFu};
  EXPECT_EQ(skip(max).advance, uint32_t((uint64_t(65535) * 0xFFFFFFFFu) >> 22));
  SkipIn pure{LeapMode::kPure, true, 65535, 0, 65536};
  EXPECT_EQ(skip(pure).advance, 0u);
}

TEST(Skip, PaperLeapsOnlyWhenDsReachesOneStep) {
  // step 0.25 mm: inv_step = 2^18. ds = 16 (0.25 mm) leaps one step; 15 does not.
  SkipIn in{LeapMode::kPaper, true, 16, 0, 1u << 18};
  EXPECT_EQ(skip(in).advance, 256u);
  in.ds = 15;
  EXPECT_EQ(skip(in).advance, 0u);
  in.ds = 64 * 10;  // 10 mm = 40 steps
  EXPECT_EQ(skip(in).advance, 40u * 256u);
}

TEST(SkipAddress, NearestVoxelAndVolumeEdges) {
  const DatapathConfig cfg;
  const Vec3i32 dims{4, 4, 4};
  auto at = [&](double x, double y, double z) {
    return skip_address({{int32_t(x * 65536), int32_t(y * 65536), int32_t(z * 65536)}, dims}, cfg);
  };
  EXPECT_TRUE(at(0, 0, 0).inside);
  EXPECT_TRUE(at(-0.49, 0, 0).inside);
  EXPECT_TRUE(at(-0.5, 0, 0).inside);  // halves round up, to voxel 0
  EXPECT_FALSE(at(-0.51, 0, 0).inside);
  EXPECT_TRUE(at(3.49, 3.49, 3.49).inside);
  EXPECT_FALSE(at(3.5, 0, 0).inside);
}

TEST(Gradient, CellIsExactOnLinearRampsAndAntisymmetric) {
  DatapathConfig cfg;
  GradCellIn in;
  // value = 10x + 20y + 30z + 100: central-difference units are twice the slope.
  for (int c = 0; c < 8; ++c)
    in.corners[c] = uint16_t(100 + 10 * (c & 1) + 20 * ((c >> 1) & 1) + 30 * ((c >> 2) & 1));
  in.w = {123, 456, 789};
  const Grad3 g = gradient_cell(in, cfg);
  EXPECT_EQ(g[0], 20 << 8);
  EXPECT_EQ(g[1], 40 << 8);
  EXPECT_EQ(g[2], 60 << 8);
  auto rng = seeded("Gradient");
  for (int n = 0; n < 20000; ++n) {
    GradCellIn a, b;
    for (int c = 0; c < 8; ++c) {
      a.corners[c] = uint16_t(rng() % 4096);
      b.corners[c ^ 1] = a.corners[c];  // mirrored in x
    }
    a.w = {uint16_t(rng() % 1024), uint16_t(rng() % 1024), uint16_t(rng() % 1024)};
    b.w = {uint16_t(1024 - a.w[0]), a.w[1], a.w[2]};
    if (a.w[0] == 0) continue;
    EXPECT_EQ(gradient_cell(a, cfg)[0], -gradient_cell(b, cfg)[0]);
  }
  EXPECT_EQ(gradient_central({{4095u << 8, 0, 7}, {0, 4095u << 8, 7}}),
            (Grad3{4095 << 8, -(4095 << 8), 0}));
}

TEST(Classify, TransparencyIsExactAndFullScaleSurvives) {
  const DatapathConfig cfg;
  const ClassifyOut zero = classify(pack_lut_word(255, 255, 255, 0), cfg);
  EXPECT_TRUE(zero.transparent);
  EXPECT_EQ(zero.rgba.a, 0u);
  const ClassifyOut full = classify(pack_lut_word(255, 0, 128, 4095), cfg);
  EXPECT_FALSE(full.transparent);
  EXPECT_EQ(full.rgba.r, 0xFFFFu);
  EXPECT_EQ(full.rgba.g, 0u);
  EXPECT_EQ(full.rgba.a, 0xFFFFu);
  EXPECT_FALSE(classify(pack_lut_word(0, 0, 0, 1), cfg).transparent);
  EXPECT_EQ(lut_index(0, cfg), 0);
  EXPECT_EQ(lut_index(127, cfg), 0);
  EXPECT_EQ(lut_index(128, cfg), 1);
  EXPECT_EQ(lut_index(4095u << 8, cfg), 4095);
  EXPECT_EQ(lut_index(0xFFFFFFFFu, cfg), 4095);
}

TEST(Shade, CosineAtTheLimits) {
  const DatapathConfig cfg;
  ShadeCosIn in;
  in.grad_scale = {65536, 65536, 32768};
  in.light = {0, 0, 65536};
  EXPECT_EQ(shade_cosine(in, cfg).cos, 65536u);  // zero gradient: lit as if facing the light
  in.g = {0, 0, -(4095 << 8)};
  EXPECT_EQ(shade_cosine(in, cfg).cos, 65536u);
  EXPECT_EQ(shade_cosine(in, cfg).spec_index, 1024);
  in.g = {4095 << 8, 0, 0};
  EXPECT_EQ(shade_cosine(in, cfg).cos, 0u);
  in.g = {0, 0, -1};  // below the gradient resolution (2^-8 value units): treated as zero
  EXPECT_EQ(shade_cosine(in, cfg).cos, 65536u);
  auto rng = seeded("Shade");
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 50000; ++n) {
    ShadeCosIn r;
    double l[3], len = 0;
    for (double& v : l) v = u(rng), len += v * v;
    len = std::sqrt(len);
    double gw[3], gl = 0, dot = 0;
    for (int a = 0; a < 3; ++a) {
      r.light[a] = int32_t(std::lround(l[a] / len * 65536));
      r.g[a] = int32_t(u(rng) * (4095 << 8));
      r.grad_scale[a] = uint32_t(16384 + rng() % 49153);
      gw[a] = double(r.g[a]) * r.grad_scale[a];
      gl += gw[a] * gw[a];
      dot += gw[a] * l[a] / len;
    }
    const ShadeCosOut o = shade_cosine(r, cfg);
    EXPECT_LE(o.cos, 65536u);
    EXPECT_NEAR(o.cos / 65536.0, std::fabs(dot) / std::sqrt(gl), 2e-3);
  }
}

TEST(Shade, ModesAndClamping) {
  const DatapathConfig cfg;
  const auto spec = make_spec_lut(24.0);
  EXPECT_EQ(spec[0], 0u);
  EXPECT_EQ(spec[1024], 65536u);
  ShadeIn in;
  in.rgba = {0xFFFF, 0x8000, 0, 0x1234};
  in.cos = 65536;
  in.ka = uint32_t(0.15 * 4096);
  in.kd = uint32_t(0.75 * 4096);
  in.ks = uint32_t(0.25 * 4096);
  in.spec_lo = in.spec_hi = spec[1024];
  in.mode = ShadeMode::kNone;
  EXPECT_EQ(shade(in, cfg), in.rgba);
  in.mode = ShadeMode::kDiffuse;
  const Rgba d = shade(in, cfg);
  EXPECT_NEAR(d.r / 65535.0, 0.9, 1e-3);
  EXPECT_EQ(d.a, 0x1234u);
  in.mode = ShadeMode::kPhong;
  const Rgba p = shade(in, cfg);
  EXPECT_EQ(p.r, 0xFFFFu);  // 0.9 + 0.25 clamps to full scale
  EXPECT_NEAR(p.b / 65535.0, 0.25, 1e-3);
  in.ka = in.kd = in.ks = 0xFFFF;  // the largest coefficients still saturate cleanly
  EXPECT_EQ(shade(in, cfg).g, 0xFFFFu);
}

TEST(Composite, OpacitySaturatesWithoutOverflowAndColourStaysBelowIt) {
  auto rng = seeded("Composite");
  for (int af : {8, 12, 16, 24}) {
    DatapathConfig cfg;
    cfg.acc_frac_bits = af;
    const uint32_t full = (1u << af) - 1;
    for (int n = 0; n < 2000; ++n) {
      Acc acc{};
      for (int s = 0; s < 200; ++s) {
        Rgba smp{uint32_t(rng() % (full + 1)), uint32_t(rng() % (full + 1)),
                 uint32_t(rng() % (full + 1)), n % 3 == 0 ? full : uint32_t(rng() % (full + 1))};
        const CompositeOut o = composite({acc, smp, false, 0}, cfg);
        ASSERT_LE(o.acc.a, 1u << af);
        ASSERT_GE(o.acc.a, acc.a);
        ASSERT_LE(o.acc.r, o.acc.a);
        ASSERT_LE(o.acc.g, o.acc.a);
        ASSERT_LE(o.acc.b, o.acc.a);
        acc = o.acc;
      }
      const auto px = pixel_of(acc, cfg);
      EXPECT_LE(px[0], px[3]);
    }
    // Opaque white at full scale saturates to exactly 1.0 and stays there.
    Acc acc{};
    for (int s = 0; s < 4; ++s) acc = composite({acc, {full, full, full, full}, false, 0}, cfg).acc;
    EXPECT_EQ(acc.a, 1u << af);
    EXPECT_EQ(pixel_of(acc, cfg)[3], 255);
  }
  const DatapathConfig cfg;
  const CompositeOut t = composite({{}, {0, 0, 0, 0xFFFF}, true, 0xF333}, cfg);
  EXPECT_TRUE(t.terminate);
  const CompositeOut off = composite({{}, {0, 0, 0, 0xFFFF}, false, 0xF333}, cfg);
  EXPECT_FALSE(off.terminate);
  // A transparent sample changes nothing.
  const Acc some{100, 200, 300, 400};
  EXPECT_EQ(composite({some, {0xFFFF, 0xFFFF, 0xFFFF, 0}, false, 0}, cfg).acc, some);
}

TEST(Registers, FrameRegsRoundTripThroughTheRegisterMap) {
  FrameRegs g;
  g.flags = {ShadeMode::kPhong, GradMode::kCell, LeapMode::kPaper, true};
  g.img_w = 512;
  g.img_h = 300;
  g.dims = {512, 511, 107};
  g.eye = {-5, 1 << 20, -(1 << 30)};
  g.dir_base = {1, -2, 3};
  g.dir_du = {4, -5, 6};
  g.dir_dv = {-7, 8, -9};
  g.step_idx = {10, 11, 12};
  g.grad_scale = {65536, 32768, 1};
  g.margin = 77;
  g.inv_step = 262144;
  g.ert_threshold = 62259;
  g.ka = 1;
  g.kd = 2;
  g.ks = 3;
  std::map<uint32_t, uint32_t> regs;
  for (const auto& [off, val] : frame_register_writes(g)) {
    EXPECT_EQ(off % 4, 0u);
    EXPECT_TRUE(regs.emplace(off, val).second) << "offset written twice: " << off;
  }
  EXPECT_EQ(frame_regs_from_registers([&](uint32_t off) { return regs.at(off); }), g);
  EXPECT_THROW(unpack_flags(3u << hw::reg::FLAGS_SHADING_SHIFT), std::invalid_argument);
}

}  // namespace
}  // namespace leapcast::dp
