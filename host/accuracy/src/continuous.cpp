#include "leapcast/accuracy/continuous.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>

namespace leapcast::accuracy {

namespace {

constexpr double kOpaque = 1.0 - 1e-9;

uint8_t quantise(double v) {
  const double s = std::floor(v * 255.0 + 0.5);
  return uint8_t(std::clamp(s, 0.0, 255.0));
}

}  // namespace

double max_alpha_between(const TransferFunction& tf, double a, double b) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  double m = std::max(tf.evaluate(lo).alpha, tf.evaluate(hi).alpha);
  for (const TfPoint& p : tf.points())
    if (p.hu > lo && p.hu < hi) m = std::max(m, p.alpha);
  return m;
}

SegmentColour preintegrate_segment(const TransferFunction& tf, double front, double back,
                                   double step_mm, const SubstepLight* light) {
  SegmentColour s;
  if (!(max_alpha_between(tf, front, back) > 0.0)) return s;
  const int m =
      int(std::clamp(std::ceil(std::abs(back - front)), 1.0, double(kMaxPreintegrationSubsteps)));
  const double d = step_mm / double(m);
  double c[3] = {0, 0, 0}, a = 0.0;
  std::vector<double> after(size_t(m), 0.0);  // the opacity after each sub-step
  int last = 0;
  for (int k = 0; k < m && a < 1.0; ++k) {
    // Midpoint of sub-step k along the segment, front to back.
    const double along = (double(k) + 0.5) / double(m);
    const TfPoint p = tf.evaluate(front + (back - front) * along);
    if (!(p.alpha > 0.0)) continue;
    const double al = p.alpha >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - p.alpha, d);
    const double w = (1.0 - a) * al;
    double rgb[3] = {p.r, p.g, p.b};
    if (light) (*light)(along, rgb);
    c[0] += w * rgb[0], c[1] += w * rgb[1], c[2] += w * rgb[2];
    a += w;
    after[size_t(k)] = a;
    last = k;
  }
  if (a > 0.0) {
    s = SegmentColour{c[0] / a, c[1] / a, c[2] / a, std::min(a, 1.0), 1.0};
    // Sub-steps that added nothing hold 0; the first whose opacity reaches a / 2, interpolated
    // within it.
    double before = 0.0;
    for (int k = 0; k <= last; ++k) {
      const double now = after[size_t(k)] > 0.0 ? after[size_t(k)] : before;
      if (now >= 0.5 * a) {
        const double f = now > before ? (0.5 * a - before) / (now - before) : 0.0;
        s.half_at = (double(k) + f) / double(m);
        break;
      }
      before = now;
    }
  }
  return s;
}

Image render_continuous(const HuField& hu, const Volume& grid, const Camera& camera,
                        const TransferFunction& tf, const Lighting& li, const Effects& fx,
                        int width, int height, const ContinuousOptions& o) {
  if (!hu) throw InputError("continuous truth: no HU field");
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw InputError("continuous truth: image size outside [1, 16384]");
  }
  if (!(o.step_mm > 0.0) || !(o.gradient_h_mm > 0.0)) {
    throw InputError("continuous truth: step and gradient h must be positive");
  }
  const CameraBasis basis = camera_basis(camera);
  const glm::dvec3 sp = grid.spacing_mm;
  const glm::dvec3 lo(-1.0), hi = glm::dvec3(grid.dims);
  const double step = o.step_mm;
  const double h = o.gradient_h_mm;
  const double stop_at = o.early_termination < 1.0 ? o.early_termination : kOpaque;
  const auto value = [&](const glm::dvec3& w) {
    return std::clamp(hu(w), double(Volume::kMinHu), double(Volume::kMaxHu));
  };
  Image image(width, height);
  if (o.hits) o.hits->assign(size_t(width) * size_t(height), RayHit{});
  const auto trace = [&](int px, int py) {
    const PixelRay ray = pixel_ray(basis, px, py, width, height);
    const glm::dvec3 dw = ray.dir;
    const glm::dvec3 di = dw / sp;
    const glm::dvec3 eye = grid.index_of_world(ray.origin);
    // The samples strictly inside the volume's interpolation box.
    const StepRange steps = steps_inside(eye, di, step, lo, hi);
    const int64_t i0 = steps.first, i1 = steps.last;
    double C[3] = {0, 0, 0}, A = 0.0;
    RayHit* hit = o.hits ? &(*o.hits)[size_t(py) * size_t(width) + size_t(px)] : nullptr;
    const bool pre = o.classification != Classification::kPost;
    double prev = 0.0;  // the previous sample's value (pre-integration's segment front)
    const bool lit = o.classification == Classification::kPreintegratedLit;
    glm::dvec3 prev_g(0.0);  // kPreintegratedLit: the previous sample's gradient
    const auto gradient_at = [&](const glm::dvec3& w) {
      if (o.gradient) return o.gradient(w);
      glm::dvec3 g(0.0);
      for (int a = 0; a < 3; ++a) {
        glm::dvec3 e(0.0);
        e[a] = h;
        g[a] = (value(w + e) - value(w - e)) / (2.0 * h);
      }
      return g;
    };
    for (int64_t i = i0; i <= i1 && A < stop_at; ++i) {
      const glm::dvec3 w = ray.origin + (double(i) * step) * dw;
      const double v = value(w);
      double rgb[3], alpha, at = 0.0;  // at: steps before sample i where the shading's gradient is
      if (pre) {
        SegmentColour s;
        if (lit) {
          // Every sample's gradient: the next segment's front needs it.
          const glm::dvec3 gb = gradient_at(w), gf = i == i0 ? gb : prev_g;
          prev_g = gb;
          const SubstepLight light = [&](double along, double c[3]) {
            if (fx.shading != Shading::kNone) {
              shade_headlight(gf + (gb - gf) * along, dw, li, fx.shading, c);
            }
          };
          s = preintegrate_segment(tf, i == i0 ? v : prev, v, step, &light);
        } else {
          s = preintegrate_segment(tf, i == i0 ? v : prev, v, step);
        }
        prev = v;
        if (!(s.alpha > 0.0)) continue;
        at = i == i0                                                  ? 0.0
             : o.classification == Classification::kPreintegratedMid  ? 0.5
             : o.classification == Classification::kPreintegratedHalf ? 1.0 - s.half_at
                                                                      : 0.0;
        rgb[0] = s.r, rgb[1] = s.g, rgb[2] = s.b, alpha = s.alpha;
      } else {
        const TfPoint p = tf.evaluate(v);
        if (!(p.alpha > 0.0)) continue;
        alpha = p.alpha >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - p.alpha, step);
        rgb[0] = p.r, rgb[1] = p.g, rgb[2] = p.b;
      }
      glm::dvec3 g(0.0);
      if (fx.shading != Shading::kNone || hit) {
        g = gradient_at(at > 0.0 ? ray.origin + ((double(i) - at) * step) * dw : w);
      }
      if (fx.shading != Shading::kNone && !lit) shade_headlight(g, dw, li, fx.shading, rgb);
      const double wgt = (1.0 - A) * alpha;
      for (int k = 0; k < 3; ++k) C[k] += wgt * rgb[k];
      A += wgt;
      if (hit && !hit->hit && A >= 0.5) *hit = RayHit{double(i) * step, g, true};
    }
    uint8_t* out = image.pixel(px, py);
    for (int k = 0; k < 3; ++k) out[k] = quantise(C[k]);
    out[3] = quantise(A);
  };
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y < r.end(); ++y)
        for (int x = 0; x < width; ++x) trace(x, y);
    });
  });
  return image;
}

}  // namespace leapcast::accuracy
