// The scalar walker: one ray at a time through walk_step-inl.h's trip on the OneRay lane type.
// For the kernels the SIMD walk does not cover (plain Pure, the paper's leap, the cell gradient,
// orthographic rays, params "packets" leap or off, "lanes" > 1). Per target like walk_step-inl.h.
#if defined(LEAPCAST_SOFTWARE_RAY_WALKER_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef LEAPCAST_SOFTWARE_RAY_WALKER_INL_H_
#undef LEAPCAST_SOFTWARE_RAY_WALKER_INL_H_
#else
#define LEAPCAST_SOFTWARE_RAY_WALKER_INL_H_
#endif

#include "walk_step-inl.h"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {

// One ray in flight: its loop state and one iteration at a time, so that a thread can keep
// several rays going at once and overlap their memory latencies (each leap depends on the
// distance it has just read, so a single ray is one long chain of dependent loads).
template <Shading S, Gradient G, LeapMode M, bool kErt, bool kPlain = false>
class RayWalker {
 public:
  void start(const FrameConstants& f, const Ray& ray) {
    ray_ = ray;
    WalkLanes<OneRay>& w = w_;
    w.ex = ray.e[0];
    w.ey = ray.e[1];
    w.ez = ray.e[2];
    w.dx = ray.d[0];
    w.dy = ray.d[1];
    w.dz = ray.d[2];
    w.wx = ray.dw[0];
    w.wy = ray.dw[1];
    w.wz = ray.dw[2];
    for (int a = 0; a < 3; ++a) {
      w.inv[a] = 0.0f;
      w.up[a] = ray.d[a] > 0.0f;
    }
    if constexpr (M == LeapMode::kLossless) detail::inv_axis_advance(f, ray, w.inv);
    w.i = ray.i0;
    w.end = ray.i1 + 1;
    w.t_paper = float(ray.i0) * f.step;
    w.t_end = ray.i0 <= ray.i1 ? float(ray.i1) * f.step : -1.0f;
    w.acc_r = w.acc_g = w.acc_b = w.acc_a = w.hit_t = 0.0f;
    w.first = -1;
    w.samples = w.shaded = w.leaps = w.ds_leaps = w.skipped = 0;
    w.live = M == LeapMode::kPaper ? !(w.t_paper > w.t_end) : w.i < w.end;
  }

  const Ray& ray() const { return ray_; }
  int next_index() const { return w_.i; }
  const float* inv_axis_advance() const { return w_.inv; }
  // Continues a started lossless ray at index i, after leap trips taken elsewhere (leap_packet)
  // that added these counts; the walker then behaves as if it had taken them itself.
  void resume(int i, uint32_t leaps, uint32_t ds_leaps, uint32_t samples, uint64_t skipped) {
    w_.i = i;
    w_.leaps += int32_t(leaps);
    w_.ds_leaps += int32_t(ds_leaps);
    w_.samples += int32_t(samples);
    w_.skipped += int32_t(skipped);
    w_.live = w_.i < w_.end;
  }

  // One iteration; false once the ray is done. Forced inline: as a call, every trip loaded and
  // stored the walker's state through `this`.
  [[gnu::always_inline]] inline bool step(const FrameConstants& f) {
    if (!w_.live) return false;
    TripCounts unused;
    if (w_.template trip<S, G, M, kPlain>(f, kErt, unused)) w_.live = false;
    return w_.live;
  }

  // Adds this ray's counters to st and returns its pixel. Every iteration leaps or takes a
  // sample position; a ray that shaded a sample hit; one whose opacity reached the threshold
  // stopped there (it is tested after every composite).
  RayResult result(const FrameConstants& f, RayStats& st) const {
    const WalkLanes<OneRay>& w = w_;
    const uint32_t iterations = uint32_t(w.leaps + w.samples);
    st.add_ray(iterations, uint32_t(w.samples), uint32_t(w.shaded), uint32_t(w.leaps),
               uint32_t(w.ds_leaps), uint64_t(w.skipped), kErt && w.acc_a >= f.ert, w.shaded > 0,
               w.hit_t, f.step);
    RayResult out;
    out.rgba[0] = w.acc_r;
    out.rgba[1] = w.acc_g;
    out.rgba[2] = w.acc_b;
    out.rgba[3] = w.acc_a;
    out.iterations = iterations;
    out.first_dense = w.first;
    return out;
  }

 private:
  Ray ray_;
  WalkLanes<OneRay> w_;
};

}  // namespace leapcast::software::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // LEAPCAST_SOFTWARE_RAY_WALKER_INL_H_
