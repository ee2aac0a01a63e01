#include "reference_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "backends.hpp"

namespace leapcast::reference {

namespace {

// Rays stop once the light still passing is below this: what is left could change no 8-bit
// pixel, and an exactly opaque ray (alpha 1) stops at once.
constexpr double kOpaque = 1.0 - 1e-9;

struct Grid {
  const Volume* vol = nullptr;
  double value(int x, int y, int z) const {
    return vol->contains(x, y, z) ? double(voxel12(vol->at(x, y, z))) : 0.0;
  }
  // Trilinear interpolation of 12-bit voxel values at index-space position q.
  double sample(const glm::dvec3& q) const {
    const glm::dvec3 b = glm::floor(q);
    const int x = int(b.x), y = int(b.y), z = int(b.z);
    const glm::dvec3 f = q - b;
    const auto lerp = [](double a, double c, double t) { return a + t * (c - a); };
    const double c00 = lerp(value(x, y, z), value(x + 1, y, z), f.x);
    const double c10 = lerp(value(x, y + 1, z), value(x + 1, y + 1, z), f.x);
    const double c01 = lerp(value(x, y, z + 1), value(x + 1, y, z + 1), f.x);
    const double c11 = lerp(value(x, y + 1, z + 1), value(x + 1, y + 1, z + 1), f.x);
    return lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z);
  }
  // The 3x3x3 Sobel gradient at voxel (x, y, z), per index unit: the central difference along
  // each axis, smoothed with [1 2 1] / 4 along the other two.
  glm::dvec3 sobel_at(int x, int y, int z) const {
    static constexpr double w[3] = {0.25, 0.5, 0.25};
    glm::dvec3 g(0.0);
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        const double wjk = w[j + 1] * w[k + 1];
        g.x += wjk * (value(x + 1, y + j, z + k) - value(x - 1, y + j, z + k));
        g.y += wjk * (value(x + j, y + 1, z + k) - value(x + j, y - 1, z + k));
        g.z += wjk * (value(x + j, y + k, z + 1) - value(x + j, y + k, z - 1));
      }
    return 0.5 * g;
  }
  // Trilinear interpolation of the voxels' Sobel gradients at q, per index unit.
  glm::dvec3 sobel(const glm::dvec3& q) const {
    const glm::dvec3 b = glm::floor(q);
    const int x = int(b.x), y = int(b.y), z = int(b.z);
    const glm::dvec3 f = q - b;
    glm::dvec3 g(0.0);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const double w = (i ? f.x : 1.0 - f.x) * (j ? f.y : 1.0 - f.y) * (k ? f.z : 1.0 - f.z);
          g += w * sobel_at(x + i, y + j, z + k);
        }
    return g;
  }
  // The analytic derivative of the trilinear cell around q, per index unit.
  glm::dvec3 cell_derivative(const glm::dvec3& q) const {
    const glm::dvec3 b = glm::floor(q);
    const int x = int(b.x), y = int(b.y), z = int(b.z);
    const glm::dvec3 f = q - b;
    double c[2][2][2];
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) c[k][j][i] = value(x + i, y + j, z + k);
    const auto lerp = [](double a, double e, double t) { return a + t * (e - a); };
    glm::dvec3 g;
    g.x = lerp(lerp(c[0][0][1] - c[0][0][0], c[0][1][1] - c[0][1][0], f.y),
               lerp(c[1][0][1] - c[1][0][0], c[1][1][1] - c[1][1][0], f.y), f.z);
    g.y = lerp(lerp(c[0][1][0] - c[0][0][0], c[0][1][1] - c[0][0][1], f.x),
               lerp(c[1][1][0] - c[1][0][0], c[1][1][1] - c[1][0][1], f.x), f.z);
    const double z0 =
        lerp(lerp(c[0][0][0], c[0][0][1], f.x), lerp(c[0][1][0], c[0][1][1], f.x), f.y);
    const double z1 =
        lerp(lerp(c[1][0][0], c[1][0][1], f.x), lerp(c[1][1][0], c[1][1][1], f.x), f.y);
    g.z = z1 - z0;
    return g;
  }
};

struct Totals : RayCounts {
  double hit_mm = 0.0;  // eye to first hit, summed over rays that hit
  Totals& operator+=(const Totals& o) {
    RayCounts::operator+=(o);
    hit_mm += o.hit_mm;
    return *this;
  }
};

uint8_t quantise(double v) {
  const double s = std::floor(v * 255.0 + 0.5);
  return uint8_t(std::clamp(s, 0.0, 255.0));
}

}  // namespace

std::vector<ParamSpec> ReferenceRenderer::params() {
  ParamSpec step = number_param("step_mm", 0.0, 0.001, 10.0,
                                "an absolute step in mm, which wins over oversample");
  step.fallback = "";  // none: the step follows the scene's
  return {
      int_param("oversample", 8, 1, 1024, "the step is the scene's step / N"),
      step,
      number_param("early_termination", 1.0, 0.0, 1.0,
                   "stop once A >= T (docs/rendering-model.md step 7), to tell its effect apart "
                   "from the other approximations; 1 runs until opaque and the Effects' "
                   "threshold is ignored",
                   true),
  };
}

ReferenceRenderer::ReferenceRenderer(const RendererOptions& options)
    : arena_(options.threads > 0 ? options.threads : tbb::task_arena::automatic) {
  if (options.threads < 0) throw InputError("reference: threads must be >= 0 (0 = all)");
  const ParamDict d("reference", params(), options.params);
  oversample_ = d.get_int("oversample");
  if (d.has("step_mm")) fixed_step_mm_ = d.get_number("step_mm");
  stop_at_ = d.get_number("early_termination");
  d.report_unused();
}

void ReferenceRenderer::set_volume(std::shared_ptr<const Volume> volume) {
  if (!volume) throw InputError("reference: set_volume() needs a volume");
  volume->validate("reference volume");
  volume_ = std::move(volume);
}

// The truth samples every position, so it has no use for Ds.
void ReferenceRenderer::set_distance_field(std::shared_ptr<const DistanceField>) {}

void ReferenceRenderer::set_transfer_function(const TransferFunction& tf) {
  tf.validate();
  tf_ = tf;
}

void ReferenceRenderer::set_lighting(const Lighting& lighting) {
  lighting.validate();
  lighting_ = lighting;
}

void ReferenceRenderer::set_effects(const Effects& effects) {
  effects.validate();
  if (effects.leap == LeapMode::kZbuffer) {
    throw InputError("reference: method 'zbuffer' is implemented by the software backend only");
  }
  effects_ = effects;
}

double ReferenceRenderer::step_mm() const {
  return fixed_step_mm_ > 0.0 ? fixed_step_mm_ : effects_.step_mm / oversample_;
}

Frame ReferenceRenderer::render(const Camera& camera, int width, int height) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!volume_) throw std::logic_error("reference: render() called before set_volume()");
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw InputError("reference: image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " outside [1, 16384]");
  }
  const CameraBasis basis = camera_basis(camera);
  const Volume& vol = *volume_;
  const Grid grid{&vol};
  const double step = step_mm();
  const glm::dvec3 sp = vol.spacing_mm;
  const glm::dvec3 lo(-1.0), hi = glm::dvec3(vol.dims);
  const double mean_spacing = (sp.x + sp.y + sp.z) / 3.0;
  const Effects fx = effects_;
  const Lighting li = lighting_;
  const TransferFunction& tf = tf_;
  const double stop_at = stop_at_ < 1.0 ? stop_at_ : kOpaque;

  Frame frame;
  frame.image = Image(width, height);
  tbb::combinable<Totals> partial;

  const auto trace = [&](int px, int py, Totals& tot) {
    const PixelRay ray = pixel_ray(basis, px, py, width, height);
    const glm::dvec3 dw = ray.dir;
    const glm::dvec3 di = dw / sp;
    const glm::dvec3 eye = vol.index_of_world(ray.origin);
    // The samples strictly inside the volume's interpolation box.
    const StepRange steps = steps_inside(eye, di, step, lo, hi);
    const auto pos = [&](int64_t i) { return eye + (double(i) * step) * di; };
    const int64_t i0 = steps.first, i1 = steps.last;
    double C[3] = {0, 0, 0}, A = 0.0;
    bool hit = false;
    for (int64_t i = i0; i <= i1 && A < stop_at; ++i) {
      const glm::dvec3 q = pos(i);
      ++tot.samples;
      const double v = grid.sample(q);
      const TfPoint p = tf.evaluate(v + Volume::kMinHu);
      if (!(p.alpha > 0.0)) continue;
      const double alpha = p.alpha >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - p.alpha, step);
      ++tot.shaded;
      if (!hit) {
        hit = true;
        ++tot.rays_hit;
        tot.hit_mm += double(i) * step;
      }
      double rgb[3] = {p.r, p.g, p.b};
      if (fx.shading != Shading::kNone) {
        glm::dvec3 g;
        if (fx.gradient == Gradient::kCentral) {
          for (int a = 0; a < 3; ++a) {
            glm::dvec3 e(0.0);
            e[a] = 1.0;
            g[a] = (grid.sample(q + e) - grid.sample(q - e)) / (2.0 * sp[a]);
          }
        } else if (fx.gradient == Gradient::kSobel) {
          g = grid.sobel(q) / sp;
        } else {
          g = grid.cell_derivative(q) / sp;
        }
        shade_headlight(g, dw, li, fx.shading, rgb);
      }
      const double w = (1.0 - A) * alpha;
      for (int k = 0; k < 3; ++k) C[k] += w * rgb[k];
      A += w;
    }
    uint8_t* out = frame.image.pixel(px, py);
    for (int k = 0; k < 3; ++k) out[k] = quantise(C[k]);
    out[3] = quantise(A);
  };

  arena_.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
      Totals& tot = partial.local();
      for (int y = r.begin(); y < r.end(); ++y) {
        for (int x = 0; x < width; ++x) trace(x, y, tot);
      }
    });
  });
  Totals total;
  partial.combine_each([&](const Totals& t) { total += t; });
  FrameStats& st = frame.stats;
  st.backend = name();
  st.method = "pure";
  st.leap_status = "off";
  st.counts() = total.counts();
  // Rays that miss the volume return before counting; every pixel is one ray, and with no
  // leaping every iteration is one sample.
  st.rays = uint64_t(width) * uint64_t(height);
  st.iterations = total.samples;
  st.empty_vox_sum = total.hit_mm / mean_spacing;
  st.counters["step_mm"] = step;
  st.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return frame;
}

}  // namespace leapcast::reference

namespace leapcast {

std::unique_ptr<Renderer> make_reference_renderer(const RendererOptions& options) {
  return std::make_unique<reference::ReferenceRenderer>(options);
}

std::vector<ParamSpec> reference_params() {
  return reference::ReferenceRenderer::params();
}

}  // namespace leapcast
