// Whole rays through small synthetic volumes, with frame registers built by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "frame_fixture.hpp"
#include "leapcast/dp/datapath.hpp"

namespace leapcast::dp {
namespace {

// A unit-spacing volume whose voxels at z >= wall_z are tissue (value 1500), air elsewhere, a
// LUT that is transparent below 1000 and opaque-ish above, and a brute-force distance field.
struct Scene {
  Vec3i32 dims{12, 12, 24};
  std::array<std::vector<uint16_t>, 8> vox, ds;
  std::vector<uint64_t> lut;
  std::array<uint32_t, 1025> spec = make_spec_lut(24.0);

  explicit Scene(int wall_z) {
    const int n = dims[0] * dims[1] * dims[2];
    std::vector<uint16_t> v(n);
    auto idx = [&](int x, int y, int z) { return (z * dims[1] + y) * dims[0] + x; };
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) v[idx(x, y, z)] = z >= wall_z || x == 11 ? 1500 : 0;
    const std::vector<uint16_t> d = test::brute_force_ds(v, dims);
    vox = split_banks(v, dims);
    ds = split_banks(d, dims);
    lut.resize(4096);
    for (int i = 0; i < 4096; ++i) {
      const uint32_t a = i < 1000 ? 0 : std::min(4095, (i - 1000) * 2);
      lut[i] = pack_lut_word(230, 150, 120, a);
    }
  }
  DeviceMemory memory() const {
    DeviceMemory m;
    for (int b = 0; b < 8; ++b) {
      m.voxel_banks[b] = vox[b];
      m.ds_banks[b] = ds[b];
    }
    m.lut = lut;
    m.spec_lut = spec;
    return m;
  }
};

// One-pixel frame from eye (index space) along dir with the given step (spacing 1 mm).
FrameRegs frame(const Scene& s, std::array<double, 3> eye, std::array<double, 3> dir, double step,
                FrameFlags flags) {
  FrameRegs g;
  g.flags = flags;
  g.img_w = g.img_h = 1;
  g.dims = s.dims;
  const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  for (int a = 0; a < 3; ++a) {
    g.eye[a] = int32_t(std::lround(eye[a] * 65536));
    g.dir_base[a] = int32_t(std::lround(dir[a] / len * 0.9 * (1 << 30)));
  }
  test::set_step_registers(g, step);
  return g;
}

TEST(Trace, EmptyRayCountsEverySampleAndStaysBlack) {
  const Scene s(100);  // no wall in z, only the x = 11 plane
  const DatapathConfig cfg;
  const FrameRegs g = frame(s, {5, 5, -3}, {0, 0, 1}, 0.5,
                            {ShadeMode::kPhong, GradMode::kCentral, LeapMode::kPure, true});
  const RayResult r = trace_ray(g, cfg, s.memory(), 0, 0);
  // z = -3 + i/2 strictly inside (-1, 24): i = 5 .. 53.
  EXPECT_EQ(r.samples, 49u);
  EXPECT_EQ(r.iterations, 49u);
  EXPECT_EQ(r.shaded, 0u);
  EXPECT_FALSE(r.hit);
  EXPECT_EQ(r.rgba, (std::array<uint8_t, 4>{0, 0, 0, 0}));
}

TEST(Trace, OpaqueWallTerminatesAtTheFirstVisibleSample) {
  const Scene s(10);
  const DatapathConfig cfg;
  const FrameRegs g = frame(s, {5, 5, 0}, {0, 0, 1}, 0.25,
                            {ShadeMode::kNone, GradMode::kCentral, LeapMode::kPure, true});
  const RayResult r = trace_ray(g, cfg, s.memory(), 0, 0);
  EXPECT_TRUE(r.hit);
  EXPECT_TRUE(r.terminated);
  // Value crosses 1000 (LUT visible) at z = 9 + 1000/1500; first sample past it is z = 9.75.
  EXPECT_EQ(r.first_hit_t, 39u << 8);
  EXPECT_GE(r.rgba[3], 242);
  EXPECT_LE(r.rgba[0], r.rgba[3]);
}

TEST(Trace, LosslessLeapEqualsPureOnRandomRays) {
  const Scene s(16);
  const DatapathConfig cfg;
  const DeviceMemory mem = s.memory();
  std::mt19937_64 rng(std::random_device{}());
  const uint64_t seed = rng();
  std::printf("Trace.Lossless seed %llu\n", static_cast<unsigned long long>(seed));
  rng.seed(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  uint64_t leaps = 0;
  for (int n = 0; n < 400; ++n) {
    std::array<double, 3> eye{5.5 + 4 * u(rng), 5.5 + 4 * u(rng), 6 + 5 * u(rng)};
    std::array<double, 3> dir{u(rng), u(rng), u(rng)};
    if (n % 4 == 0) dir = {0, 0, 1};                 // axis-aligned
    if (n % 4 == 1) dir = {u(rng) * 0.05, 1, 0.01};  // parallel to the wall
    const double step = 0.1 + 0.5 * (u(rng) + 1);
    for (ShadeMode sh : {ShadeMode::kNone, ShadeMode::kPhong}) {
      for (GradMode gm : {GradMode::kCentral, GradMode::kCell}) {
        const FrameRegs pure = frame(s, eye, dir, step, {sh, gm, LeapMode::kPure, n % 2 == 0});
        FrameRegs leap = pure;
        leap.flags.leap = LeapMode::kLossless;
        const RayResult a = trace_ray(pure, cfg, mem, 0, 0);
        const RayResult b = trace_ray(leap, cfg, mem, 0, 0);
        ASSERT_EQ(a.rgba, b.rgba) << n;
        ASSERT_EQ(a.samples, a.iterations) << n;
        ASSERT_EQ(b.samples + b.leaps, b.iterations) << n;
        ASSERT_LE(b.samples, a.samples) << n;
        ASSERT_EQ(a.shaded, b.shaded) << n;
        ASSERT_EQ(a.first_hit_t, b.first_hit_t) << n;
        ASSERT_EQ(a.terminated, b.terminated) << n;
        ASSERT_LE(b.iterations, a.iterations) << n;
        leaps += b.leaps;
      }
    }
  }
  EXPECT_GT(leaps, 100u);
}

TEST(Trace, PaperModeLeapsAndStaysFinite) {
  const Scene s(16);
  const DatapathConfig cfg;
  const FrameRegs pure = frame(s, {5, 5, 0}, {0, 0, 1}, 0.25,
                               {ShadeMode::kDiffuse, GradMode::kCell, LeapMode::kPure, true});
  FrameRegs paper = pure;
  paper.flags.leap = LeapMode::kPaper;
  const RayResult a = trace_ray(pure, cfg, s.memory(), 0, 0);
  const RayResult b = trace_ray(paper, cfg, s.memory(), 0, 0);
  EXPECT_GT(b.leaps, 0u);
  EXPECT_LT(b.iterations, a.iterations);
  EXPECT_TRUE(b.hit);
  EXPECT_NEAR(double(b.first_hit_t), double(a.first_hit_t), 256.0 * 2);
}

}  // namespace
}  // namespace leapcast::dp
