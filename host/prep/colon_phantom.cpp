// A patient-like abdomen with a colon: the paper's "patient" data set, synthesised.
//
// The colon is a tube around a smooth 3-D centre line (a Catmull-Rom spline through hand-placed
// control points from the caecum to the rectum, plus gentle seed-dependent wiggles). Its radius
// varies along the length (25 mm at the caecum, 12-13 mm in the sigmoid), ring-shaped haustral
// folds constrict it periodically, and its ends are closed by the tube's round caps, so the
// lumen is one enclosed air component. Gravity points along -y: the tagged fluid pool lies in
// the low part of the ascending colon, between two folds.
//
// Each voxel's value is painted in layers (air, body fat, soft tissue, spine, gas pockets,
// pericolic fat, colon wall, polyps, lumen contents), each blended by the coverage of its shape
// so that every surface has a one-voxel partial-volume ramp, then noise is added.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "leapcast/huge_pages.hpp"
#include "phantom_detail.hpp"

namespace leapcast::prep::detail {

namespace {

constexpr int kAirHu = -1000;
constexpr int kFatHu = -100;
constexpr int kSoftHu = 40;
constexpr int kWallHu = 45;
constexpr int kPolypHu = 55;
constexpr int kFluidHu = 550;
constexpr int kCorticalHu = 1100;
constexpr int kCancellousHu = 700;
constexpr int kDiscHu = 80;

// Centre line control points as fractions of the volume's extent: caecum, ascending colon,
// hepatic flexure, transverse colon (anterior, so higher y), splenic flexure, descending and
// sigmoid colon, rectum. Parts that pass each other stay >= 0.2 of the extent apart.
constexpr std::array<std::array<double, 3>, 15> kControl = {{
    {0.24, 0.50, 0.22},
    {0.22, 0.50, 0.40},
    {0.23, 0.51, 0.60},
    {0.28, 0.56, 0.79},
    {0.40, 0.68, 0.74},
    {0.55, 0.70, 0.70},
    {0.68, 0.63, 0.79},
    {0.76, 0.55, 0.86},
    {0.78, 0.48, 0.65},
    {0.77, 0.46, 0.42},
    {0.72, 0.52, 0.25},
    {0.60, 0.63, 0.20},
    {0.48, 0.58, 0.29},
    {0.44, 0.47, 0.19},
    {0.50, 0.43, 0.10},
}};

// Radius (mm at full size) against fraction of the colon's length.
constexpr std::array<std::array<double, 2>, 9> kRadius = {{
    {0.00, 25.0},
    {0.12, 23.0},
    {0.25, 21.0},
    {0.50, 20.0},
    {0.62, 17.0},
    {0.75, 15.0},
    {0.85, 12.5},
    {0.93, 14.0},
    {1.00, 18.0},
}};
constexpr double kMinDefaultRadiusMm = 12.5 * 0.94;  // lowest knot times the lowest modulation

constexpr double kWallMm = 2.5;
constexpr double kPericolicFatMm = 6.0;
constexpr double kSubcutaneousFatMm = 15.0;
constexpr double kFoldPeriodMm = 30.0;
constexpr double kFoldHalfWidthMm = 2.0;
constexpr double kFoldDepth = 0.22;  // fraction of the local radius
constexpr double kFoldsFrom = 0.03, kFoldsTo = 0.92;
constexpr double kPoolFrom = 0.08, kPoolTo = 0.19;
constexpr double kPoolDepth = 0.4;  // fraction of the radius at the pool's lowest point
constexpr std::array<double, 6> kPolypAt = {0.27, 0.40, 0.52, 0.64, 0.76, 0.86};
constexpr std::array<double, 6> kPolypRadiusMm = {1.5, 2.0, 2.5, 3.0, 4.0, 5.0};
constexpr double kPolypInset = 0.4;
constexpr double kSpineRadiusMm = 16.0;
constexpr double kSpineShellMm = 3.0;
constexpr double kVertebraMm = 32.0;
constexpr double kDiscMm = 6.0;
constexpr int kPockets = 6;

constexpr int kBlock = 8;
constexpr int kTile = 32;

struct Segment {
  glm::dvec3 a;
  glm::dvec3 u;  // unit direction
  double length;
  double arc;  // arc length at a
};

// The colon's centre line as a polyline with arc length and a parallel-transported frame.
struct CentreLine {
  std::vector<glm::dvec3> pts;
  std::vector<double> arc;
  std::vector<glm::dvec3> tangent, normal, binormal;

  double length() const { return arc.back(); }
  size_t segment_at(double s) const {
    const auto it = std::upper_bound(arc.begin(), arc.end(), s);
    const size_t i = it == arc.begin() ? 0 : static_cast<size_t>(it - arc.begin()) - 1;
    return std::min(i, pts.size() - 2);
  }
  glm::dvec3 point(double s) const {
    const size_t i = segment_at(s);
    const double f = std::clamp((s - arc[i]) / (arc[i + 1] - arc[i]), 0.0, 1.0);
    return pts[i] + (pts[i + 1] - pts[i]) * f;
  }
  glm::dvec3 direction(double s) const {
    const size_t i = segment_at(s);
    return glm::normalize(pts[i + 1] - pts[i]);
  }
};

glm::dvec3 catmull_rom(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                       const glm::dvec3& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

// Resamples a dense polyline at (nearly) uniform arc-length steps, keeping both ends.
std::vector<glm::dvec3> resample(const std::vector<glm::dvec3>& dense, double step) {
  std::vector<double> arc(dense.size(), 0.0);
  for (size_t i = 1; i < dense.size(); ++i)
    arc[i] = arc[i - 1] + glm::length(dense[i] - dense[i - 1]);
  const int n = std::max(1, static_cast<int>(std::round(arc.back() / step)));
  std::vector<glm::dvec3> out;
  size_t j = 0;
  for (int k = 0; k <= n; ++k) {
    const double s = arc.back() * k / n;
    while (j + 2 < dense.size() && arc[j + 1] < s) ++j;
    const double f = std::clamp((s - arc[j]) / (arc[j + 1] - arc[j]), 0.0, 1.0);
    out.push_back(dense[j] + (dense[j + 1] - dense[j]) * f);
  }
  return out;
}

CentreLine make_centre_line(const std::vector<glm::dvec3>& pts) {
  CentreLine c;
  c.pts = pts;
  const size_t n = pts.size();
  c.arc.assign(n, 0.0);
  for (size_t i = 1; i < n; ++i) c.arc[i] = c.arc[i - 1] + glm::length(pts[i] - pts[i - 1]);
  c.tangent.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3 d = pts[std::min(i + 1, n - 1)] - pts[i == 0 ? 0 : i - 1];
    c.tangent[i] = glm::normalize(d);
  }
  c.normal.resize(n);
  c.binormal.resize(n);
  glm::dvec3 nrm = glm::cross(c.tangent[0], glm::dvec3{1.0, 0.0, 0.0});
  if (glm::length(nrm) < 1e-3) nrm = glm::cross(c.tangent[0], glm::dvec3{0.0, 1.0, 0.0});
  nrm = glm::normalize(nrm);
  for (size_t i = 0; i < n; ++i) {
    nrm = glm::normalize(nrm - glm::dot(nrm, c.tangent[i]) * c.tangent[i]);
    c.normal[i] = nrm;
    c.binormal[i] = glm::cross(c.tangent[i], nrm);
  }
  return c;
}

double piecewise_radius(double t) {
  for (size_t i = 1; i < kRadius.size(); ++i) {
    if (t <= kRadius[i][0]) {
      const double f = (t - kRadius[i - 1][0]) / (kRadius[i][0] - kRadius[i - 1][0]);
      const double sm = f * f * (3.0 - 2.0 * f);
      return kRadius[i - 1][1] + (kRadius[i][1] - kRadius[i - 1][1]) * sm;
    }
  }
  return kRadius.back()[1];
}

double segment_distance2(const Segment& seg, const glm::dvec3& p, double* along) {
  const glm::dvec3 d = p - seg.a;
  const double t = std::clamp(glm::dot(d, seg.u), 0.0, seg.length);
  *along = t;
  const glm::dvec3 e = d - seg.u * t;
  return glm::dot(e, e);
}

double segment_distance(const Segment& seg, const glm::dvec3& p, double* arc) {
  double t = 0.0;
  const double d2 = segment_distance2(seg, p, &t);
  if (arc) *arc = seg.arc + t;
  return std::sqrt(d2);
}

// Everything a voxel's value depends on, fixed before the voxel loop.
struct ColonModel {
  glm::dvec3 sp, extent;
  double ramp = 1.0;
  Psf psf;  // how each surface is blurred; psf.reach bounds every cull below
  double sigma = 0.0;
  uint64_t seed_key = 0;
  double g = 1.0, gr = 1.0;  // scale of the body and of the colon's cross-section
  CentreLine line;           // ground truth, ~1 mm vertices
  std::vector<Segment> segments;
  // Radius without and with folds, tabulated along the arc.
  double table_step = 0.05;
  std::vector<float> radius_tab, constricted_tab;
  double radius_max = 0.0, radius_min = 1e30;
  double wall = 0.0, pericolic = 0.0, influence = 0.0;
  double fold_period = 0.0, fold_half_width = 0.0, fold_first = 0.0;
  int fold_count = 0;
  double pool_from = 0.0, pool_to = 0.0, pool_level_y = 0.0;
  int pool_hu = kFluidHu;  // air for the phantom without tagged fluid
  // Body: elliptic cylinder along z.
  double body_cx = 0.0, body_cy = 0.0, body_a = 0.0, body_b = 0.0, subcutaneous = 0.0;
  // Spine: cylinder along z.
  double spine_x = 0.0, spine_y = 0.0, spine_r = 0.0, spine_shell = 0.0, vertebra = 0.0, disc = 0.0;
  std::vector<PhantomPolyp> polyps;
  std::vector<std::pair<glm::dvec3, double>> pockets;

  double table(const std::vector<float>& tab, double s) const {
    const double f = std::clamp(s / table_step, 0.0, static_cast<double>(tab.size() - 1));
    const size_t i = std::min(static_cast<size_t>(f), tab.size() - 2);
    const double w = f - static_cast<double>(i);
    return tab[i] * (1.0 - w) + tab[i + 1] * w;
  }
  double radius(double s) const { return table(radius_tab, s); }
  // d constricted / ds: the folds' slope, which tilts the lumen's normal along the axis.
  double constricted_slope(double s) const {
    return (table(constricted_tab, s + table_step) - table(constricted_tab, s - table_step)) /
           (2.0 * table_step);
  }
  double constricted(double s) const { return table(constricted_tab, s); }

  double body_sd(double x, double y) const {
    const double dx = (x - body_cx) / body_a, dy = (y - body_cy) / body_b;
    const double f = std::sqrt(dx * dx + dy * dy);
    if (f < 1e-12) return -std::min(body_a, body_b);
    const double gx = dx / (body_a * f), gy = dy / (body_b * f);
    return (f - 1.0) / std::sqrt(gx * gx + gy * gy);
  }
  // The direction of body_sd's gradient (that of the ellipse's implicit function).
  glm::dvec3 body_grad(double x, double y) const {
    return {(x - body_cx) / (body_a * body_a), (y - body_cy) / (body_b * body_b), 0.0};
  }

  // Distance from p to the centre line, with the arc length of the nearest point, by brute force
  // over all segments (used only while placing things, never per voxel).
  double line_distance(const glm::dvec3& p, double* arc) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& seg : segments) {
      double s = 0.0;
      const double d = segment_distance(seg, p, &s);
      if (d < best) {
        best = d;
        if (arc) *arc = s;
      }
    }
    return best;
  }
};

// The grid's spacing, the noise and the scales of the body (g) and of the colon's cross-section
// (gr) for dims.
ColonModel scaled_model(const PhantomOptions& options, glm::ivec3 dims) {
  ColonModel m;
  m.sp = phantom_spacing_mm("colon");
  m.extent = glm::dvec3(dims - 1) * m.sp;
  m.ramp = (m.sp.x + m.sp.y + m.sp.z) / 3.0;
  m.psf = make_psf(options, m.sp, m.ramp);
  m.sigma = options.noise_sigma_hu;
  m.seed_key = splitmix64(options.seed);
  const glm::ivec3 full = default_phantom_dims("colon");
  m.g = std::min({1.0, static_cast<double>(dims.x) / full.x, static_cast<double>(dims.y) / full.y,
                  static_cast<double>(dims.z) / full.z});
  // The cross-section shrinks with the grid but never below a radius of 6 voxels.
  m.gr = std::max(m.g, 6.0 * std::max(m.sp.x, m.sp.y) / kMinDefaultRadiusMm);
  return m;
}

// The centre line as a dense polyline: a spline through the control points, then low-frequency
// wiggles of seed-dependent phase.
std::vector<glm::dvec3> wiggled_spline(const ColonModel& m, GeometryRng& rng) {
  std::vector<glm::dvec3> ctrl;
  for (const auto& c : kControl) ctrl.push_back(glm::dvec3{c[0], c[1], c[2]} * m.extent);
  std::vector<glm::dvec3> dense;
  constexpr int kPerSpan = 200;
  const size_t spans = ctrl.size() - 1;
  for (size_t i = 0; i < spans; ++i) {
    const glm::dvec3& p0 = ctrl[i == 0 ? 0 : i - 1];
    const glm::dvec3& p3 = ctrl[std::min(i + 2, ctrl.size() - 1)];
    for (int k = 0; k < kPerSpan; ++k) {
      dense.push_back(catmull_rom(p0, ctrl[i], ctrl[i + 1], p3, static_cast<double>(k) / kPerSpan));
    }
  }
  dense.push_back(ctrl.back());
  const double wiggle = 0.012 * std::min({m.extent.x, m.extent.y, m.extent.z});
  const std::array<double, 3> freq = {5.0, 7.0, 4.0};
  std::array<double, 3> phase{};
  for (double& p : phase) p = rng.uniform(0.0, 2.0 * std::numbers::pi);
  for (size_t i = 0; i < dense.size(); ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(dense.size() - 1);
    // The ends stay put so the caps stay where the control points put them.
    const double env = std::sin(std::numbers::pi * t);
    for (int a = 0; a < 3; ++a) {
      dense[i][a] += wiggle * env * std::sin(2.0 * std::numbers::pi * freq[a] * t + phase[a]);
    }
  }
  return dense;
}

// The fine centre line (~1 mm vertices, the ground truth) and the coarse segments the voxel loop
// searches, both from the dense polyline.
void set_centre_line(ColonModel& m, const std::vector<glm::dvec3>& dense) {
  m.line = make_centre_line(resample(dense, 1.0));
  const double length = m.line.length();
  const std::vector<glm::dvec3> coarse = resample(dense, std::max(1.0, 3.0 * m.gr));
  double arc = 0.0;
  for (size_t i = 0; i + 1 < coarse.size(); ++i) {
    const glm::dvec3 d = coarse[i + 1] - coarse[i];
    const double len = glm::length(d);
    m.segments.push_back({coarse[i], d / len, len, arc});
    arc += len;
  }
  // The coarse polyline is a hair shorter than the fine one; scale its arc to the same length so
  // that radius and fold positions agree between them.
  const double scale = length / arc;
  for (Segment& s : m.segments) s.arc *= scale;
}

// Wall and fat thicknesses, the folds, and the radius without and with folds along the arc.
void tabulate_radius(ColonModel& m, GeometryRng& rng) {
  const double length = m.line.length();
  m.wall = std::max(kWallMm * m.gr, 2.0 * m.sp.x);
  m.pericolic = std::max(kPericolicFatMm * m.gr, 2.0 * m.sp.x);
  m.fold_period = kFoldPeriodMm * m.gr;
  m.fold_half_width = std::max(kFoldHalfWidthMm * m.gr, 1.5 * m.sp.x);
  m.fold_first = kFoldsFrom * length;
  m.fold_count = static_cast<int>((kFoldsTo - kFoldsFrom) * length / m.fold_period) + 1;
  const double mod_phase = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const size_t n_tab = static_cast<size_t>(length / m.table_step) + 2;
  m.radius_tab.resize(n_tab);
  m.constricted_tab.resize(n_tab);
  for (size_t i = 0; i < n_tab; ++i) {
    const double s = static_cast<double>(i) * m.table_step;
    const double t = std::clamp(s / length, 0.0, 1.0);
    const double r = piecewise_radius(t) * m.gr *
                     (1.0 + 0.06 * std::sin(2.0 * std::numbers::pi * 7.0 * t + mod_phase));
    const double k = std::clamp(std::round((s - m.fold_first) / m.fold_period), 0.0,
                                static_cast<double>(m.fold_count - 1));
    const double u = (s - (m.fold_first + k * m.fold_period)) / m.fold_half_width;
    const double c = std::cos(0.5 * std::numbers::pi * u);
    const double bump = std::abs(u) < 1.0 ? c * c : 0.0;
    m.radius_tab[i] = static_cast<float>(r);
    m.constricted_tab[i] = static_cast<float>(r * (1.0 - kFoldDepth * bump));
    m.radius_max = std::max(m.radius_max, r);
    m.radius_min = std::min(m.radius_min, r);
  }
  m.influence = m.radius_max + m.wall + m.pericolic + m.psf.reach;
}

// Fluid pool: between the folds nearest the pool's ends, filled to kPoolDepth of the radius above
// the lowest point of the lumen there.
void place_pool(ColonModel& m) {
  const double length = m.line.length();
  const auto fold_centre = [&](double s) {
    const double k = std::clamp(std::round((s - m.fold_first) / m.fold_period), 0.0,
                                static_cast<double>(m.fold_count - 1));
    return m.fold_first + k * m.fold_period;
  };
  m.pool_from = fold_centre(kPoolFrom * length);
  m.pool_to = fold_centre(kPoolTo * length);
  double lowest = std::numeric_limits<double>::infinity(), lowest_r = 0.0;
  for (double s = m.pool_from; s <= m.pool_to; s += 0.5) {
    const double bottom = m.line.point(s).y - m.radius(s);
    if (bottom < lowest) {
      lowest = bottom;
      lowest_r = m.radius(s);
    }
  }
  m.pool_level_y = lowest + kPoolDepth * lowest_r;
}

// Polyps: midway between folds, at a seed-dependent angle around the wall.
void place_polyps(ColonModel& m, GeometryRng& rng) {
  const double length = m.line.length();
  const auto fold_mid = [&](double s) {
    const double k = std::clamp(std::floor((s - m.fold_first) / m.fold_period), 0.0,
                                static_cast<double>(m.fold_count - 2));
    return m.fold_first + (k + 0.5) * m.fold_period;
  };
  for (size_t i = 0; i < kPolypAt.size(); ++i) {
    const double s = fold_mid((kPolypAt[i] + rng.uniform(-0.01, 0.01)) * length);
    const double rp = std::max(kPolypRadiusMm[i] * m.gr, 2.0 * m.sp.x);
    const double angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const size_t vi = m.line.segment_at(s);
    const glm::dvec3 radial =
        std::cos(angle) * m.line.normal[vi] + std::sin(angle) * m.line.binormal[vi];
    m.polyps.push_back({m.line.point(s) + (m.radius(s) - kPolypInset * rp) * radial, rp, kPolypHu});
  }
}

// Body, subcutaneous fat and spine.
void place_body_and_spine(ColonModel& m) {
  m.body_cx = 0.5 * m.extent.x;
  m.body_cy = 0.5 * m.extent.y;
  m.body_a = 0.46 * m.extent.x;
  m.body_b = 0.38 * m.extent.y;
  m.subcutaneous = std::max(kSubcutaneousFatMm * m.g, 2.0 * m.sp.x);
  m.spine_x = 0.5 * m.extent.x;
  m.spine_y = 0.22 * m.extent.y;
  m.spine_r = std::max(kSpineRadiusMm * m.g, 4.0 * m.sp.x);
  m.spine_shell = std::max(kSpineShellMm * m.g, 1.5 * m.sp.x);
  m.vertebra = std::max(kVertebraMm * m.g, 8.0 * m.sp.z);
  m.disc = std::max(kDiscMm * m.g, 2.0 * m.sp.z);
}

// Small-bowel gas: spheres in soft tissue, well clear of the colon, the spine and each other.
void place_pockets(ColonModel& m, GeometryRng& rng) {
  for (int tries = 0; tries < 4000 && static_cast<int>(m.pockets.size()) < kPockets; ++tries) {
    const double r = std::max(rng.uniform(4.0, 9.0) * m.g, 3.0 * m.sp.x);
    const glm::dvec3 c{rng.uniform(0.2, 0.8) * m.extent.x, rng.uniform(0.3, 0.75) * m.extent.y,
                       rng.uniform(0.1, 0.9) * m.extent.z};
    const double clearance = 4.0 * m.gr + r;
    if (m.body_sd(c.x, c.y) > -(m.subcutaneous + clearance)) continue;
    if (std::hypot(c.x - m.spine_x, c.y - m.spine_y) < m.spine_r + clearance) continue;
    double arc = 0.0;
    const double d = m.line_distance(c, &arc);
    if (d < m.radius(arc) + m.wall + m.pericolic + clearance) continue;
    bool apart = true;
    for (const auto& [pc, pr] : m.pockets) apart = apart && glm::length(c - pc) > pr + clearance;
    if (apart) m.pockets.emplace_back(c, r);
  }
}

// The first axis (0, 1, 2) on which the colon and its fat leave the volume, or -1 when they fit.
int misfit_axis(const ColonModel& m) {
  for (const glm::dvec3& p : m.line.pts) {
    double arc = 0.0;
    m.line_distance(p, &arc);
    const double reach = m.radius(arc) + m.wall + m.pericolic;
    for (int a = 0; a < 3; ++a) {
      if (p[a] - reach < 0.0 || p[a] + reach > m.extent[a]) return a;
    }
  }
  return -1;
}

// The model for dims. If the colon and its fat do not fit inside the grid, sets *misfit to the
// first axis it crosses (0, 1, 2); *misfit is -1 when it fits. The steps draw from one random
// sequence in this order, so the order is part of the phantom's bytes.
ColonModel build_model(const PhantomOptions& options, glm::ivec3 dims, int* misfit) {
  ColonModel m = scaled_model(options, dims);
  GeometryRng rng(options.seed);
  set_centre_line(m, wiggled_spline(m, rng));
  tabulate_radius(m, rng);
  place_pool(m);
  place_polyps(m, rng);
  place_body_and_spine(m);
  place_pockets(m, rng);
  *misfit = misfit_axis(m);
  return m;
}

// The value of one voxel before noise. cands are the segments that can be nearest to it.
double colon_value(const ColonModel& m, const glm::dvec3& p,
                   const std::vector<const Segment*>& cands,
                   const std::vector<const PhantomPolyp*>& polyps,
                   const std::vector<const std::pair<glm::dvec3, double>*>& pockets) {
  const Psf& f = m.psf;
  constexpr glm::dvec3 kY{0.0, 1.0, 0.0}, kZ{0.0, 0.0, 1.0};
  double v = kAirHu;
  const double body = m.body_sd(p.x, p.y);
  const glm::dvec3 body_n = m.body_grad(p.x, p.y);
  v = blend(v, kFatHu, f.cover(body, body_n));
  v = blend(v, kSoftHu, f.cover(body + m.subcutaneous, body_n));

  const double sx = p.x - m.spine_x, sy = p.y - m.spine_y;
  const double spine = std::sqrt(sx * sx + sy * sy) - m.spine_r;
  if (spine < f.reach) {
    const glm::dvec3 spine_n{sx, sy, 0.0};
    v = blend(v, kCorticalHu, f.cover(spine, spine_n));
    v = blend(v, kCancellousHu, f.cover(spine + m.spine_shell, spine_n));
    const double zz = std::fmod(p.z, m.vertebra);
    const double disc = std::abs(zz - 0.5 * m.vertebra) - (0.5 * m.vertebra - 0.5 * m.disc);
    v = blend(v, kDiscHu, f.cover(spine, spine_n) * f.cover(-disc, kZ));
  }
  for (const auto* pk : pockets)
    v = blend(v, kAirHu, f.cover(glm::length(p - pk->first) - pk->second, p - pk->first));

  if (cands.empty()) return v;
  double r2 = std::numeric_limits<double>::infinity(), s = 0.0;
  const Segment* nearest = nullptr;
  for (const Segment* seg : cands) {
    double t = 0.0;
    const double d2 = segment_distance2(*seg, p, &t);
    if (d2 < r2) {
      r2 = d2;
      s = seg->arc + t;
      nearest = seg;
    }
  }
  const double r = std::sqrt(r2);
  const double outer = r - m.radius(s);
  if (outer > m.wall + m.pericolic + f.reach) return v;
  // The tube's normal: away from the nearest point of the centre line (the radius varies too
  // slowly along it to tilt the outer surfaces; the folds do tilt the lumen's).
  glm::dvec3 radial{0.0}, axis{0.0};
  if (f.band_limited) {
    axis = nearest->u;
    const glm::dvec3 d = p - nearest->a;
    radial = d - axis * std::clamp(glm::dot(d, axis), 0.0, nearest->length);
  }
  v = blend(v, kFatHu, f.cover(outer - m.wall - m.pericolic, radial));
  const double in_colon = f.cover(outer - m.wall, radial);
  v = blend(v, kWallHu, in_colon);
  double lumen_sd = r - m.constricted(s);
  glm::dvec3 lumen_n{0.0};
  if (f.band_limited && r > 0.0) {
    lumen_n = radial / r - m.constricted_slope(s) * axis;
    // On a fold's flank r - constricted(s) grows sqrt(1 + slope^2) times faster than the distance
    // to the wall (up to 4 times on the half-size phantom's folds), so without this the erf would
    // blur the flanks that many times less than the PSF: the first-order distance f / |grad f|.
    lumen_sd /= glm::length(lumen_n);
  }
  for (const PhantomPolyp* pp : polyps) {
    const double d = glm::length(p - pp->centre_mm) - pp->radius_mm;
    v = blend(v, pp->hu, f.cover(d, p - pp->centre_mm) * in_colon);
    if (-d > lumen_sd) {
      lumen_sd = -d;
      lumen_n = pp->centre_mm - p;
    }
  }
  const double lumen = f.cover(lumen_sd, lumen_n);
  if (lumen <= 0.0) return v;
  const double fluid = f.cover(p.y - m.pool_level_y, kY) * f.cover(m.pool_from - s, axis) *
                       f.cover(s - m.pool_to, axis);
  return blend(v, blend(kAirHu, m.pool_hu, fluid), lumen);
}

void paint(const ColonModel& m, Volume& vol) {
  const glm::ivec3 dims = vol.dims;
  const glm::ivec3 tiles = (dims + (kTile - 1)) / kTile;
  const size_t tile_count = static_cast<size_t>(tiles.x) * tiles.y * tiles.z;
  const auto centre_and_reach = [&](glm::ivec3 lo, glm::ivec3 hi) {
    const glm::dvec3 a = glm::dvec3(lo) * m.sp, b = glm::dvec3(hi - 1) * m.sp;
    return std::pair<glm::dvec3, double>{0.5 * (a + b), 0.5 * glm::length(b - a)};
  };
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tile_count, 1), [&](const tbb::blocked_range<size_t>& range) {
        std::vector<const Segment*> tile_segs, block_segs;
        std::vector<double> dist;
        std::vector<const PhantomPolyp*> near_polyps;
        std::vector<const std::pair<glm::dvec3, double>*> near_pockets;
        for (size_t t = range.begin(); t != range.end(); ++t) {
          const glm::ivec3 tc{static_cast<int>(t % tiles.x),
                              static_cast<int>((t / tiles.x) % tiles.y),
                              static_cast<int>(t / (static_cast<size_t>(tiles.x) * tiles.y))};
          const glm::ivec3 tlo = tc * kTile, thi = glm::min(tlo + kTile, dims);
          const auto [tcentre, treach] = centre_and_reach(tlo, thi);
          tile_segs.clear();
          for (const Segment& seg : m.segments) {
            if (segment_distance(seg, tcentre, nullptr) <= m.influence + treach)
              tile_segs.push_back(&seg);
          }
          for (int bz = tlo.z; bz < thi.z; bz += kBlock)
            for (int by = tlo.y; by < thi.y; by += kBlock)
              for (int bx = tlo.x; bx < thi.x; bx += kBlock) {
                const glm::ivec3 blo{bx, by, bz}, bhi = glm::min(blo + kBlock, thi);
                const auto [bcentre, breach] = centre_and_reach(blo, bhi);
                // A voxel's nearest segment is within (nearest to the block centre) + 2 * reach of
                // the block centre, since distances are 1-Lipschitz.
                block_segs.clear();
                dist.resize(tile_segs.size());
                double nearest = std::numeric_limits<double>::infinity();
                for (size_t i = 0; i < tile_segs.size(); ++i) {
                  dist[i] = segment_distance(*tile_segs[i], bcentre, nullptr);
                  nearest = std::min(nearest, dist[i]);
                }
                if (nearest <= m.influence + breach) {
                  for (size_t i = 0; i < tile_segs.size(); ++i) {
                    if (dist[i] <= nearest + 2.0 * breach) block_segs.push_back(tile_segs[i]);
                  }
                }
                near_polyps.clear();
                for (const PhantomPolyp& pp : m.polyps) {
                  if (glm::length(pp.centre_mm - bcentre) <= pp.radius_mm + breach + m.psf.reach)
                    near_polyps.push_back(&pp);
                }
                near_pockets.clear();
                for (const auto& pk : m.pockets) {
                  if (glm::length(pk.first - bcentre) <= pk.second + breach + m.psf.reach)
                    near_pockets.push_back(&pk);
                }
                for (int z = blo.z; z < bhi.z; ++z)
                  for (int y = blo.y; y < bhi.y; ++y)
                    for (int x = blo.x; x < bhi.x; ++x) {
                      const glm::dvec3 p = glm::dvec3(x, y, z) * m.sp;
                      const size_t idx = vol.index(x, y, z);
                      const double value = colon_value(m, p, block_segs, near_polyps, near_pockets);
                      vol.hu[idx] = to_hu(value + m.sigma * voxel_noise(m.seed_key, idx));
                    }
              }
        }
      });
}

// colon_value() at any point: the continuous object. The segments, polyps and pockets that can
// matter are looked up per cubic cell (chosen as paint() chooses them per block, so the value is
// exactly colon_value() with every segment), built on the first call.
class ColonField {
 public:
  explicit ColonField(ColonModel m) : m_(std::move(m)) {}

  double operator()(const glm::dvec3& p) const {
    std::call_once(built_, [this] { build(); });
    const glm::dvec3 c = (p - lo_) / cell_;
    const glm::ivec3 i(glm::floor(c));
    if (i.x < 0 || i.y < 0 || i.z < 0 || i.x >= n_.x || i.y >= n_.y || i.z >= n_.z) {
      return colon_value(m_, p, all_segs_, all_polyps_, all_pockets_);
    }
    const Cell& cell =
        cells_[(size_t(i.z) * size_t(n_.y) + size_t(i.y)) * size_t(n_.x) + size_t(i.x)];
    return colon_value(m_, p, cell.segs, cell.polyps, cell.pockets);
  }

 private:
  struct Cell {
    std::vector<const Segment*> segs;
    std::vector<const PhantomPolyp*> polyps;
    std::vector<const std::pair<glm::dvec3, double>*> pockets;
  };

  void build() const {
    for (const Segment& seg : m_.segments) all_segs_.push_back(&seg);
    for (const PhantomPolyp& pp : m_.polyps) all_polyps_.push_back(&pp);
    for (const auto& pk : m_.pockets) all_pockets_.push_back(&pk);
    const glm::dvec3 margin = 2.0 * m_.sp;
    lo_ = -margin;
    const glm::dvec3 size = m_.extent + 2.0 * margin;
    cell_ = std::max(2.0, std::max({size.x, size.y, size.z}) / 96.0);
    n_ = glm::ivec3(glm::ceil(size / cell_));
    cells_.resize(size_t(n_.x) * size_t(n_.y) * size_t(n_.z));
    const double reach = 0.5 * std::sqrt(3.0) * cell_;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, cells_.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
          std::vector<double> dist(m_.segments.size());
          for (size_t k = r.begin(); k != r.end(); ++k) {
            const glm::ivec3 i{int(k % size_t(n_.x)), int((k / size_t(n_.x)) % size_t(n_.y)),
                               int(k / (size_t(n_.x) * size_t(n_.y)))};
            const glm::dvec3 centre = lo_ + (glm::dvec3(i) + 0.5) * cell_;
            Cell& cell = cells_[k];
            double nearest = std::numeric_limits<double>::infinity();
            for (size_t j = 0; j < m_.segments.size(); ++j) {
              dist[j] = segment_distance(m_.segments[j], centre, nullptr);
              nearest = std::min(nearest, dist[j]);
            }
            if (nearest <= m_.influence + reach) {
              for (size_t j = 0; j < m_.segments.size(); ++j) {
                if (dist[j] <= nearest + 2.0 * reach) cell.segs.push_back(&m_.segments[j]);
              }
            }
            for (const PhantomPolyp& pp : m_.polyps) {
              if (glm::length(pp.centre_mm - centre) <= pp.radius_mm + reach + m_.psf.reach)
                cell.polyps.push_back(&pp);
            }
            for (const auto& pk : m_.pockets) {
              if (glm::length(pk.first - centre) <= pk.second + reach + m_.psf.reach)
                cell.pockets.push_back(&pk);
            }
          }
        });
  }

  ColonModel m_;
  mutable std::once_flag built_;
  mutable glm::dvec3 lo_{0.0};
  mutable double cell_ = 1.0;
  mutable glm::ivec3 n_{0};
  mutable std::vector<Cell> cells_;
  mutable std::vector<const Segment*> all_segs_;
  mutable std::vector<const PhantomPolyp*> all_polyps_;
  mutable std::vector<const std::pair<glm::dvec3, double>*> all_pockets_;
};

}  // namespace

// The lumen keeps a radius of at least 6 voxels however small the grid, so a small grid must still
// be long enough, along every axis, for the colon's path at that radius. Rather than a formula,
// the refusal names the smallest size along the axis that failed (the path depends on the seed).
std::string too_small_message(const PhantomOptions& options, glm::ivec3 dims, int axis) {
  const auto fits = [&](int n) {
    glm::ivec3 d = dims;
    d[axis] = n;
    int misfit = -1;
    build_model(options, d, &misfit);
    return misfit < 0;
  };
  const std::string size =
      std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
  std::string msg = "colon phantom: grid " + size + " is too small for the colon";
  // Binary search between the refused size and a size that fits, if one does within 16 times.
  int lo = dims[axis], hi = lo;
  while (hi < 16 * lo && !fits(hi)) hi *= 2;
  if (!fits(hi)) return msg + " (its lumen keeps a radius of at least 6 voxels)";
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (fits(mid) ? hi : lo) = mid;
  }
  const char* names[] = {"x", "y", "z"};
  glm::ivec3 d = dims;
  d[axis] = hi;
  return msg +
         ": its lumen keeps a radius of at least 6 voxels, so with the other sizes as given " +
         names[axis] + " must be at least " + std::to_string(hi) + " (e.g. " + std::to_string(d.x) +
         "x" + std::to_string(d.y) + "x" + std::to_string(d.z) + ")";
}

Phantom make_colon(const PhantomOptions& options, glm::ivec3 dims) {
  if (std::min({dims.x, dims.y, dims.z}) < 48) {
    throw InputError("colon phantom: grid must be at least 48 voxels on every axis");
  }
  int misfit = -1;
  ColonModel m = build_model(options, dims, &misfit);
  if (misfit >= 0) throw InputError(too_small_message(options, dims, misfit));
  if (!options.tagged_fluid) m.pool_hu = kAirHu;
  Phantom out;
  out.volume.dims = dims;
  out.volume.spacing_mm = m.sp;
  out.volume.origin_mm = {0.0, 0.0, 0.0};
  out.volume.hu = zeroed<int16_t>(out.volume.voxel_count());
  paint(m, out.volume);
  auto field = std::make_shared<const ColonField>(m);
  out.hu_at = [field](const glm::dvec3& p) { return (*field)(p); };
  out.polyps = m.polyps;
  out.lumen_path_mm = m.line.pts;

  // Camera: on the centre line midway between folds just past the pool, looking down the colon.
  const double s_cam = m.pool_to + 1.5 * m.fold_period;
  out.camera.position = m.line.point(s_cam);
  out.camera.look_at = out.camera.position + 20.0 * m.gr * m.line.direction(s_cam);
  out.camera.up = up_for(out.camera.look_at - out.camera.position);
  out.camera.fov_y_deg = 90.0;

  nlohmann::json polyps = nlohmann::json::array();
  for (const PhantomPolyp& p : out.polyps) {
    double arc = 0.0;
    m.line_distance(p.centre_mm, &arc);
    polyps.push_back({{"centre_mm", to_json(p.centre_mm)},
                      {"radius_mm", p.radius_mm},
                      {"hu", p.hu},
                      {"arc_mm", arc}});
  }
  nlohmann::json pockets = nlohmann::json::array();
  for (const auto& [c, r] : m.pockets)
    pockets.push_back({{"centre_mm", to_json(c)}, {"radius_mm", r}});
  nlohmann::json path = nlohmann::json::array();
  for (const glm::dvec3& q : out.lumen_path_mm) path.push_back(to_json(q));
  out.sidecar = {
      {"phantom", "colon"},
      {"seed", options.seed},
      {"dims", to_json(dims)},
      {"spacing_mm", to_json(m.sp)},
      {"origin_mm", to_json(out.volume.origin_mm)},
      {"geometry_scale", m.g},
      {"cross_section_scale", m.gr},
      {"noise_sigma_hu", m.sigma},
      {"partial_volume_ramp_mm", m.ramp},
      {"gravity", to_json(glm::dvec3{0.0, -1.0, 0.0})},
      {"hu",
       {{"air", kAirHu},
        {"fat", kFatHu},
        {"soft_tissue", kSoftHu},
        {"colon_wall", kWallHu},
        {"polyp", kPolypHu},
        {"tagged_fluid", kFluidHu},
        {"cortical_bone", kCorticalHu},
        {"cancellous_bone", kCancellousHu},
        {"disc", kDiscHu}}},
      {"lumen",
       {{"length_mm", m.line.length()},
        {"radius_mm_min", m.radius_min},
        {"radius_mm_max", m.radius_max},
        {"wall_mm", m.wall},
        {"pericolic_fat_mm", m.pericolic}}},
      {"folds",
       {{"first_arc_mm", m.fold_first},
        {"period_mm", m.fold_period},
        {"count", m.fold_count},
        {"half_width_mm", m.fold_half_width},
        {"depth_fraction_of_radius", kFoldDepth}}},
      {"fluid_pool",
       {{"arc_mm", {m.pool_from, m.pool_to}}, {"level_y_mm", m.pool_level_y}, {"hu", m.pool_hu}}},
      {"body",
       {{"centre_xy_mm", {m.body_cx, m.body_cy}},
        {"semi_axes_mm", {m.body_a, m.body_b}},
        {"subcutaneous_fat_mm", m.subcutaneous}}},
      {"spine",
       {{"axis_xy_mm", {m.spine_x, m.spine_y}},
        {"radius_mm", m.spine_r},
        {"cortical_shell_mm", m.spine_shell},
        {"vertebra_period_mm", m.vertebra},
        {"disc_mm", m.disc}}},
      {"gas_pockets", pockets},
      {"polyps", polyps},
      {"lumen_path_mm", path},
      {"camera", to_json(out.camera)},
  };
  // Only when on, so today's sidecars stay as they were.
  if (m.psf.band_limited) out.sidecar["scanner_psf_fwhm_mm"] = psf_json(m.psf);
  return out;
}

}  // namespace leapcast::prep::detail
