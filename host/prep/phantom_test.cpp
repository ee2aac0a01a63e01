#include "leapcast/prep/phantom.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace leapcast::prep {
namespace {

PhantomOptions small(const std::string& kind, uint64_t seed = 7, int threads = 0) {
  PhantomOptions o;
  o.kind = kind;
  o.seed = seed;
  o.threads = threads;
  o.dims = kind == "pipe" ? glm::ivec3{96, 96, 64} : glm::ivec3{128, 128, 112};
  return o;
}

int hu_at(const Volume& v, const glm::dvec3& mm) {
  const glm::ivec3 i = glm::ivec3(glm::round(v.index_of_world(mm)));
  EXPECT_TRUE(v.contains(i.x, i.y, i.z));
  return v.at(i.x, i.y, i.z);
}

class PhantomKinds : public ::testing::TestWithParam<std::string> {};

TEST_P(PhantomKinds, SameSeedSameBytesForAnyThreadCount) {
  const Phantom one = make_phantom(small(GetParam(), 11, 1));
  const Phantom two = make_phantom(small(GetParam(), 11, 2));
  const Phantom again = make_phantom(small(GetParam(), 11, 0));
  EXPECT_EQ(one.volume.hu, two.volume.hu);
  EXPECT_EQ(one.volume.hu, again.volume.hu);
  EXPECT_EQ(one.sidecar, two.sidecar);
}

// The continuous object at a voxel centre is that voxel's value before noise.
// The continuous object at a voxel centre is that voxel's value before noise, with or without
// the scanner's PSF.
class PhantomPsfs : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(PhantomPsfs, ContinuousFieldIsTheNoiseFreeVoxelAtCentres) {
  PhantomOptions o = small(std::get<0>(GetParam()), 3);
  o.noise_sigma_hu = 0.0;
  if (std::get<1>(GetParam())) o.scanner_psf_mm = glm::dvec3{0.0};
  const Phantom p = make_phantom(o);
  ASSERT_TRUE(p.hu_at);
  const Volume& v = p.volume;
  size_t checked = 0, off = 0;
  for (int z = 0; z < v.dims.z; z += 3)
    for (int y = 0; y < v.dims.y; y += 2)
      for (int x = 0; x < v.dims.x; x += 2) {
        const double c = p.hu_at(v.world_of_index(glm::dvec3(x, y, z)));
        const double clamped = std::clamp(c, double(Volume::kMinHu), double(Volume::kMaxHu));
        if (std::abs(clamped - v.at(x, y, z)) > 0.5 + 1e-9) ++off;
        ++checked;
      }
  EXPECT_EQ(off, 0u) << "of " << checked;
  // Between voxels it is continuous: halfway between two centres it lies between their values
  // on a wall's ramp far more often than not, and it is never outside the tissue range.
  for (double t : {0.25, 0.5, 0.75}) {
    const double c = p.hu_at(v.world_of_index(glm::dvec3(v.dims.x / 2 + t, v.dims.y / 2, 10)));
    EXPECT_TRUE(std::isfinite(c));
    EXPECT_GE(c, -1000.0);
    EXPECT_LE(c, 1100.0);
  }
}

INSTANTIATE_TEST_SUITE_P(KindsAndPsfs, PhantomPsfs,
                         ::testing::Combine(::testing::Values("pipe", "colon"), ::testing::Bool()));

TEST_P(PhantomKinds, DifferentSeedDifferentNoise) {
  const Phantom a = make_phantom(small(GetParam(), 1));
  const Phantom b = make_phantom(small(GetParam(), 2));
  ASSERT_EQ(a.volume.hu.size(), b.volume.hu.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.volume.hu.size(); ++i) differ += a.volume.hu[i] != b.volume.hu[i];
  EXPECT_GT(differ, a.volume.hu.size() / 2);
}

TEST_P(PhantomKinds, VolumeAndSidecarDescribeTheGrid) {
  const PhantomOptions o = small(GetParam());
  const Phantom p = make_phantom(o);
  EXPECT_NO_THROW(p.volume.validate("phantom"));
  EXPECT_EQ(p.volume.dims, o.dims);
  EXPECT_EQ(p.volume.spacing_mm, phantom_spacing_mm(o.kind));
  EXPECT_EQ(p.sidecar.at("phantom"), o.kind);
  EXPECT_EQ(p.sidecar.at("seed"), o.seed);
  EXPECT_EQ(p.sidecar.at("dims"), nlohmann::json::array({o.dims.x, o.dims.y, o.dims.z}));
  EXPECT_EQ(p.sidecar.at("polyps").size(), p.polyps.size());
  EXPECT_EQ(p.sidecar.at("lumen_path_mm").size(), p.lumen_path_mm.size());
  EXPECT_NO_THROW(p.camera.validate());
}

TEST_P(PhantomKinds, PolypCentresAreTissueWhereTheSidecarSays) {
  const Phantom p = make_phantom(small(GetParam()));
  ASSERT_GE(p.polyps.size(), GetParam() == "pipe" ? 3u : 5u);
  for (const auto& j : p.sidecar.at("polyps")) {
    const glm::dvec3 c{j.at("centre_mm")[0], j.at("centre_mm")[1], j.at("centre_mm")[2]};
    const int hu = hu_at(p.volume, c);
    EXPECT_GT(hu, -100) << "polyp at " << c.x << "," << c.y << "," << c.z;
    EXPECT_LT(hu, 200);
  }
}

TEST_P(PhantomKinds, CameraAndPathAreInAir) {
  const Phantom p = make_phantom(small(GetParam()));
  EXPECT_LT(hu_at(p.volume, p.camera.position), -900);
  ASSERT_GE(p.lumen_path_mm.size(), 10u);
  for (const glm::dvec3& q : p.lumen_path_mm) ASSERT_LT(hu_at(p.volume, q), -700);
}

INSTANTIATE_TEST_SUITE_P(Kinds, PhantomKinds, ::testing::Values("pipe", "colon"));

TEST(PipePhantom, PaperSizeHasTheStatedGeometry) {
  PhantomOptions o;
  o.kind = "pipe";
  const Phantom p = make_phantom(o);
  EXPECT_EQ(p.volume.dims, glm::ivec3(512, 512, 107));
  const auto& pipe = p.sidecar.at("pipe");
  EXPECT_DOUBLE_EQ(pipe.at("inner_radius_mm").get<double>(), 20.0);
  const double cx = pipe.at("axis_mm")[0], cy = pipe.at("axis_mm")[1];
  // Along +x from the axis at mid-length: air to 20 mm, plastic to 23 mm, air beyond.
  const double z = 53.0;
  EXPECT_LT(hu_at(p.volume, {cx + 18.5, cy, z}), -900);
  EXPECT_GT(hu_at(p.volume, {cx + 21.5, cy, z}), 80);
  EXPECT_LT(hu_at(p.volume, {cx + 25.0, cy, z}), -900);
  // The end caps close the lumen.
  EXPECT_GT(hu_at(p.volume, {cx, cy, 1.0}), 80);
  EXPECT_GT(hu_at(p.volume, {cx, cy, 105.0}), 80);
  for (const PhantomPolyp& pp : p.polyps) {
    EXPECT_GE(2.0 * pp.radius_mm, 3.0);
    EXPECT_LE(2.0 * pp.radius_mm, 8.0);
  }
}

TEST(PipePhantom, NoiseHasTheRequestedSpread) {
  PhantomOptions o = small("pipe");
  o.noise_sigma_hu = 15.0;
  const Phantom p = make_phantom(o);
  // Voxels well outside the pipe are air plus noise (HU clamped at -1024 below).
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int z = 0; z < p.volume.dims.z; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < p.volume.dims.x; ++x) {
        const double v = p.volume.at(x, y, z);
        sum += v;
        sum2 += v * v;
        ++n;
      }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, -1000.0, 2.0);
  EXPECT_NEAR(sd, 15.0, 2.0);
}

TEST(ColonPhantom, HasFluidBoneFatAndPocketsWhereTheSidecarSays) {
  const Phantom p = make_phantom(small("colon"));
  const auto& s = p.sidecar;
  ASSERT_GE(s.at("gas_pockets").size(), 3u);
  for (const auto& g : s.at("gas_pockets")) {
    const glm::dvec3 c{g.at("centre_mm")[0], g.at("centre_mm")[1], g.at("centre_mm")[2]};
    EXPECT_LT(hu_at(p.volume, c), -900);
  }
  const glm::dvec3 spine{s.at("spine").at("axis_xy_mm")[0], s.at("spine").at("axis_xy_mm")[1], 0.0};
  const double r = s.at("spine").at("radius_mm");
  // Cortical shell: halfway into it at a vertebra's mid-height.
  const double period = s.at("spine").at("vertebra_period_mm");
  EXPECT_GT(hu_at(p.volume,
                  spine + glm::dvec3{r - 0.3 * s.at("spine").at("cortical_shell_mm").get<double>(),
                                     0.0, 0.5 * period}),
            700);
  // The fluid pool: 1 mm below its level, under the centre line within its arc range, is tagged
  // fluid wherever the lumen reaches that low.
  const double level = s.at("fluid_pool").at("level_y_mm");
  const double a0 = s.at("fluid_pool").at("arc_mm")[0], a1 = s.at("fluid_pool").at("arc_mm")[1];
  int fluid = 0, air = 0;
  double arc = 0.0;
  for (size_t i = 1; i < p.lumen_path_mm.size(); ++i) {
    arc += glm::length(p.lumen_path_mm[i] - p.lumen_path_mm[i - 1]);
    if (arc < a0 + 2.0 || arc > a1 - 2.0) continue;
    const glm::dvec3 q{p.lumen_path_mm[i].x, level - 1.0, p.lumen_path_mm[i].z};
    const int hu = hu_at(p.volume, q);
    fluid += hu > 300 ? 1 : 0;
    air += hu < -700 ? 1 : 0;
  }
  EXPECT_EQ(air, 0);
  EXPECT_GT(fluid, 5);
  // Subcutaneous fat at the side of the body.
  const double bx = s.at("body").at("centre_xy_mm")[0], by = s.at("body").at("centre_xy_mm")[1];
  const double ba = s.at("body").at("semi_axes_mm")[0];
  const double fat = s.at("body").at("subcutaneous_fat_mm");
  EXPECT_NEAR(hu_at(p.volume, {bx + ba - 0.5 * fat, by, 50.0}), -100, 60);
  EXPECT_LT(hu_at(p.volume, {1.0, 1.0, 50.0}), -900);
}

TEST(ColonPhantom, PaperSizeRadiiAndPolypsAreInRange) {
  PhantomOptions o;
  o.kind = "colon";
  o.noise_sigma_hu = 0.0;
  const Phantom p = make_phantom(o);
  EXPECT_EQ(p.volume.dims, glm::ivec3(512, 512, 411));
  EXPECT_GE(p.sidecar.at("lumen").at("radius_mm_min").get<double>(), 11.5);
  EXPECT_LE(p.sidecar.at("lumen").at("radius_mm_max").get<double>(), 26.5);
  ASSERT_GE(p.polyps.size(), 5u);
  for (const PhantomPolyp& pp : p.polyps) {
    EXPECT_GE(2.0 * pp.radius_mm, 3.0);
    EXPECT_LE(2.0 * pp.radius_mm, 10.0);
    EXPECT_GT(hu_at(p.volume, pp.centre_mm), 0);
  }
}

// A Halton point set (bases 2, 3, 5, 7) through Box-Muller: n quasi-random offsets drawn from
// the anisotropic Gaussian of per-axis sigma. Low-discrepancy, so the average of a step over
// them converges far faster than with pseudo-random points.
std::vector<glm::dvec3> gaussian_cloud(const glm::dvec3& sigma, int n) {
  const auto halton = [](int i, int base) {
    double f = 1.0, r = 0.0;
    for (int k = i; k > 0; k /= base) {
      f /= base;
      r += f * (k % base);
    }
    return r;
  };
  std::vector<glm::dvec3> out;
  for (int i = 1; i <= n; ++i) {
    const double r1 = std::sqrt(-2.0 * std::log(halton(i, 2))), t1 = 2.0 * M_PI * halton(i, 3);
    const double r2 = std::sqrt(-2.0 * std::log(halton(i, 5))), t2 = 2.0 * M_PI * halton(i, 7);
    out.push_back(glm::dvec3{r1 * std::cos(t1), r1 * std::sin(t1), r2 * std::cos(t2)} * sigma);
  }
  return out;
}

// The FWHM of the default PSF is each axis's spacing.
glm::dvec3 default_sigma(const std::string& kind) {
  return phantom_spacing_mm(kind) / (2.0 * std::sqrt(2.0 * std::log(2.0)));
}

// The erf profile in the signed distance against the brute-force blur of the sharp object: the
// same phantom with a vanishing PSF, averaged over a Gaussian cloud of the scanner's PSF around
// each point. Points straddle the surfaces (within 1.5 sigma of them) where the profile matters.
struct QuadratureError {
  double max_abs = 0.0;
  int points = 0;
  glm::dvec3 worst{0.0};
  double band = 0.0, quadrature = 0.0;
  std::string where() const {
    return "of " + std::to_string(points) + " points; worst at (" + std::to_string(worst.x) + ", " +
           std::to_string(worst.y) + ", " + std::to_string(worst.z) + "): erf profile " +
           std::to_string(band) + " HU, quadrature " + std::to_string(quadrature) + " HU";
  }
};

// How far along u from c the lumen's surface lies (midway between air and the wall's 45 HU), by a
// 0.25 mm march and bisection within 30 mm; none when the march leaves the lumen nowhere.
std::optional<double> surface_distance(const Phantom& p, const glm::dvec3& c, const glm::dvec3& u) {
  double lo = 0.0, hi = 0.0;
  while (hi < 30.0 && p.hu_at(c + hi * u) < -477.5) hi += 0.25;
  if (hi >= 30.0) return std::nullopt;
  lo = hi - 0.25;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (p.hu_at(c + mid * u) < -477.5 ? lo : hi) = mid;
  }
  return lo;
}

// A small noiseless phantom, band-limited by the scanner's PSF at its spacing.
PhantomOptions noiseless_band(const std::string& kind) {
  PhantomOptions o = small(kind, 3);
  o.noise_sigma_hu = 0.0;
  o.scanner_psf_mm = glm::dvec3{0.0};
  return o;
}

// The arc length at each vertex of a polyline, from its first.
std::vector<double> arc_lengths(const std::vector<glm::dvec3>& path) {
  std::vector<double> arc{0.0};
  for (size_t i = 1; i < path.size(); ++i)
    arc.push_back(arc.back() + glm::length(path[i] - path[i - 1]));
  return arc;
}

QuadratureError quadrature_error(const std::string& kind, const std::vector<glm::dvec3>& points) {
  PhantomOptions o = noiseless_band(kind);
  const Phantom band = make_phantom(o);
  o.scanner_psf_mm = glm::dvec3{1e-6};
  const Phantom sharp = make_phantom(o);
  const std::vector<glm::dvec3> cloud = gaussian_cloud(default_sigma(kind), 8192);
  QuadratureError e;
  for (const glm::dvec3& p : points) {
    double sum = 0.0;
    for (const glm::dvec3& d : cloud) sum += sharp.hu_at(p + d);
    const double q = sum / double(cloud.size()), b = band.hu_at(p);
    if (std::abs(q - b) > e.max_abs) e = {std::abs(q - b), e.points, p, b, q};
    ++e.points;
  }
  return e;
}

// The pipe's walls: radial ones (in-plane sigma) and the cap's face (the slices' sigma), on the
// pipe's 1150 HU steps.
TEST(BandLimitedPhantom, PipeMatchesAQuadratureOfTheSharpObject) {
  const Phantom p = make_phantom(small("pipe", 3));
  const auto& pipe = p.sidecar.at("pipe");
  const double cx = pipe.at("axis_mm")[0], cy = pipe.at("axis_mm")[1];
  const double r = pipe.at("inner_radius_mm"), wall = pipe.at("wall_mm");
  const double z_lo = pipe.at("lumen_z_mm")[0];
  const glm::dvec3 s = default_sigma("pipe");
  std::vector<glm::dvec3> pts;
  for (double t : {-1.5, -0.5, 0.0, 0.5, 1.5}) {
    for (double a : {0.3, 1.9, 4.0}) {
      const glm::dvec3 u{std::cos(a), std::sin(a), 0.0};
      pts.push_back(glm::dvec3{cx, cy, 26.0} + (r + t * s.x) * u);
      pts.push_back(glm::dvec3{cx, cy, 26.0} + (r + wall + t * s.x) * u);
    }
    pts.push_back({cx + 1.0, cy, z_lo + t * s.z});
  }
  const QuadratureError e = quadrature_error("pipe", pts);
  // Seen: up to 12.4 HU, on the inner wall (radius 3.75 mm): its curvature, as in the colon.
  EXPECT_LT(e.max_abs, 20.0) << e.where();
}

// The colon's lumen wall where a ray from the centre line crosses it, a quarter of a fold period
// from a fold (clear of its ridge and of the polyps midway), past the fluid pool. On a fold's
// crest, whose radius of curvature is about sigma, the planar approximation does not hold: there
// the erf profile is up to ~160 HU off the quadrature (docs/image-quality.md).
TEST(BandLimitedPhantom, ColonMatchesAQuadratureOfTheSharpObject) {
  const Phantom band = make_phantom(noiseless_band("colon"));
  const glm::dvec3 s = default_sigma("colon");
  const auto& folds = band.sidecar.at("folds");
  const double first = folds.at("first_arc_mm"), period = folds.at("period_mm");
  const double length = band.sidecar.at("lumen").at("length_mm");
  const std::vector<double> arc = arc_lengths(band.lumen_path_mm);
  std::vector<size_t> sites;
  for (int k = 0; first + (k + 0.25) * period < 0.9 * length; k += 3) {
    const double at = first + (k + 0.25) * period;
    if (at < 0.3 * length) continue;
    sites.push_back(size_t(std::lower_bound(arc.begin(), arc.end(), at) - arc.begin()));
  }
  std::vector<glm::dvec3> pts;
  for (size_t i : sites) {
    const glm::dvec3 c = band.lumen_path_mm[i];
    const glm::dvec3 tangent =
        glm::normalize(band.lumen_path_mm[i + 1] - band.lumen_path_mm[i - 1]);
    glm::dvec3 u = glm::normalize(glm::cross(tangent, glm::dvec3{0.0, 0.0, 1.0}));
    for (int side = 0; side < 2; ++side, u = glm::normalize(glm::cross(tangent, u))) {
      const std::optional<double> at = surface_distance(band, c, u);
      if (!at) continue;
      for (double t : {-1.0, 0.0, 1.0}) pts.push_back(c + (*at + t * s.x) * u);
    }
  }
  ASSERT_GE(pts.size(), 18u);
  const QuadratureError e = quadrature_error("colon", pts);
  // 3 % of the 1045 HU step. Seen: up to 24 HU, mostly the tube's curvature (a radius of about
  // 4 mm moves the blurred surface by about sigma^2 / 2R, which the planar profile ignores).
  EXPECT_LT(e.max_abs, 35.0) << e.where();
}

// The folds' flanks, halfway up each side of a fold (where its slope is steepest, up to about 4
// on this phantom): the lumen's distance there is radial, sqrt(1 + slope^2) times the distance to
// the flank, so it must be divided by its gradient's length or the erf blurs the flanks that
// many times less than the PSF. Seen: up to 83 HU off the quadrature with the division (the
// slope changes within a sigma there, which the first-order distance ignores), 182 HU without.
TEST(BandLimitedPhantom, ColonFoldFlanksMatchAQuadratureOfTheSharpObject) {
  const Phantom band = make_phantom(noiseless_band("colon"));
  const glm::dvec3 s = default_sigma("colon");
  const auto& folds = band.sidecar.at("folds");
  const double first = folds.at("first_arc_mm"), period = folds.at("period_mm");
  const double half = folds.at("half_width_mm");
  const double length = band.sidecar.at("lumen").at("length_mm");
  const std::vector<double> arc = arc_lengths(band.lumen_path_mm);
  std::vector<glm::dvec3> pts;
  for (int k = 0; first + k * period < 0.9 * length; k += 3) {
    for (double side : {-0.5, 0.5}) {
      const double at = first + k * period + side * half;
      if (at < 0.3 * length) continue;
      const size_t i = size_t(std::lower_bound(arc.begin(), arc.end(), at) - arc.begin());
      // The centre line's point at exactly that arc, between vertices i - 1 and i.
      const double w = (at - arc[i - 1]) / (arc[i] - arc[i - 1]);
      const glm::dvec3 c = band.lumen_path_mm[i - 1] * (1.0 - w) + band.lumen_path_mm[i] * w;
      const glm::dvec3 tangent =
          glm::normalize(band.lumen_path_mm[i + 1] - band.lumen_path_mm[i - 1]);
      const glm::dvec3 u = glm::normalize(glm::cross(tangent, glm::dvec3{0.0, 0.0, 1.0}));
      const std::optional<double> d = surface_distance(band, c, u);
      if (!d) continue;
      for (double t : {-1.0, 0.0, 1.0}) pts.push_back(c + (*d + t * s.x) * u);
    }
  }
  ASSERT_GE(pts.size(), 9u);
  const QuadratureError e = quadrature_error("colon", pts);
  EXPECT_LT(e.max_abs, 120.0) << e.where();
}

TEST(Phantom, RejectsBadOptions) {
  PhantomOptions o;
  o.kind = "torus";
  EXPECT_THROW(make_phantom(o), InputError);
  o.kind = "pipe";
  o.dims = {0, 10, 10};
  EXPECT_THROW(make_phantom(o), InputError);
  o.dims = {16, 16, 16};
  EXPECT_THROW(make_phantom(o), InputError);
  o.kind = "colon";
  o.dims = {40, 40, 40};
  EXPECT_THROW(make_phantom(o), InputError);
  o.dims = {128, 128, 112};
  o.noise_sigma_hu = -1.0;
  EXPECT_THROW(make_phantom(o), InputError);
  o.noise_sigma_hu = 15.0;
  o.scanner_psf_mm = glm::dvec3{0.5, -1.0, 0.5};
  EXPECT_THROW(make_phantom(o), InputError);
  EXPECT_THROW(default_phantom_dims("cube"), InputError);
}

}  // namespace
}  // namespace leapcast::prep
