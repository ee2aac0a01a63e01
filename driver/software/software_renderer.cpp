#include "software_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "backends.hpp"
#include "leap_packet.hpp"
#include "packet_walk.hpp"

// The scalar walker, for this build's static Highway target only: it runs on plain scalars
// (walk_step-inl.h), so there is nothing to dispatch.
#include <hwy/highway.h>

#include "ray_walker-inl.h"

namespace leapcast::software {

namespace {

// The most rays a thread keeps in flight at once (params "lanes").
constexpr int kMaxLanes = 8;

int arena_threads(int threads) {
  if (threads < 0) {
    throw InputError("software: threads must be >= 0 (0 = all), got " + std::to_string(threads));
  }
  return threads == 0 ? tbb::task_arena::automatic : threads;
}

Partition parse_partition(const ParamDict& params) {
  Partition p;
  p.kind = params.get_choice("partition") == "tiles" ? PartitionKind::kTiles
                                                     : PartitionKind::kInterleaved;
  if (params.has("tile")) {
    parse_grid(params.get_text("tile"), params.backend() + ": tile", &p.tile_w, &p.tile_h);
  }
  if (params.has("interleave")) {
    parse_grid(params.get_text("interleave"), params.backend() + ": interleave", &p.px, &p.py);
  }
  return p;
}

SoftwareRenderer::Packets parse_packets(const ParamDict& params) {
  using P = SoftwareRenderer::Packets;
  const std::string v = params.get_choice("packets");
  return v == "on" ? P::kOn : v == "leap" ? P::kLeap : P::kOff;
}

// The brick edge's log2, 0 for rows.
int parse_layout(const ParamDict& params) {
  if (params.get_choice("layout") == "rows") {
    if (params.has("brick")) params.fail("brick needs layout=bricks");
    return 0;
  }
  const std::string brick = params.get_choice("brick");
  for (int log2 = kMinBrickLog2; log2 <= kMaxBrickLog2; ++log2) {
    if (brick == std::to_string(1 << log2)) return log2;
  }
  return kDefaultBrickLog2;
}

std::vector<std::string> brick_choices() {
  std::vector<std::string> c;
  for (int log2 = kMinBrickLog2; log2 <= kMaxBrickLog2; ++log2)
    c.push_back(std::to_string(1 << log2));
  return c;
}

}  // namespace

// What every task of a frame shares besides the FrameConstants.
struct FrameJob {
  FrameConstants f;
  CameraBasis basis;
  glm::dvec3 eye_index;  // padded index space
  // Orthographic: a ray's origin is eye_index + sx*ortho_right + sy*ortho_up (padded index
  // space), sx and sy as in the Camera comment.
  glm::dvec3 ortho_right{0.0}, ortho_up{0.0};
  glm::dvec3 inv_spacing;
  int width = 0, height = 0;
  Image* image = nullptr;
  uint32_t* iterations = nullptr;    // optional per-pixel output
  const int* start_after = nullptr;  // biopsy reuse: previous frame's first dense sample
  int* first_dense = nullptr;        // biopsy reuse: this frame's first dense sample
  int lanes = 1;
  bool packets = false;  // lossless leap: the leap trips of 16 rays at a time in SIMD lanes
  bool walk = false;     // leap and cell-test pure: whole rays in SIMD lanes (packet_walk.hpp)
  RaySetup rays;         // for ray_directions, with walk
  // With walk: detail::screen_x of every pixel column and screen_y of every row (width and
  // height entries), and RayStats::exact_hit_scale of the step.
  const double* screen_x = nullptr;
  const double* screen_y = nullptr;
  double hit_scale = 0.0;
};

namespace {

bool inside(const FrameConstants& f, const float q[3]) {
  return q[0] > f.lo[0] && q[0] < f.hi[0] && q[1] > f.lo[1] && q[1] < f.hi[1] && q[2] > f.lo[2] &&
         q[2] < f.hi[2];
}

bool index_inside(const FrameConstants& f, const Ray& r, int i) {
  float q[3];
  detail::position(r, float(i) * f.step, q);
  return inside(f, q);
}

// The sample indices [i0, i1] that ray r takes inside the support box, from the box cut [tmin,
// tmax] computed in double: the end indices are settled on the float positions the loop will
// compute, so that "strictly inside" is decided on exactly the positions that are sampled.
void settle_indices(const FrameConstants& f, Ray& r, double tmin, double tmax) {
  if (!(tmin <= tmax)) return;
  // The fix-ups below settle any rounding of these two.
  const double inv_step = 1.0 / double(f.step);
  const double first = std::ceil(tmin * inv_step), last = std::floor(tmax * inv_step);
  if (first > f.max_index) return;
  int i0 = int(first);
  int i1 = int(std::min(last, double(f.max_index)));
  while (i0 <= i1 && !index_inside(f, r, i0)) ++i0;
  while (i1 >= i0 && !index_inside(f, r, i1)) --i1;
  if (i0 > i1) return;
  while (i0 > 0 && index_inside(f, r, i0 - 1)) --i0;
  while (i1 < f.max_index && index_inside(f, r, i1 + 1)) ++i1;
  r.i0 = i0;
  r.i1 = i1;
}

// The ray through pixel (x, y) and the sample indices it takes inside the support box.
// ray_directions (packet_walk.cpp) repeats the part before settle_indices for many rays at once;
// keep the two in step.
Ray make_ray(const FrameJob& job, int x, int y) {
  const double aspect = double(job.width) / double(job.height);
  glm::dvec3 dw, eye = job.eye_index;
  if (job.basis.ortho) {
    const double sx = (2.0 * (x + 0.5) / job.width - 1.0) * aspect;
    const double sy = 1.0 - 2.0 * (y + 0.5) / job.height;
    dw = job.basis.forward;
    eye += sx * job.ortho_right + sy * job.ortho_up;
  } else {
    const double sx = detail::screen_x(x, job.width, job.basis.tan_half_fov, aspect);
    const double sy = detail::screen_y(y, job.height, job.basis.tan_half_fov);
    dw = glm::normalize(job.basis.forward + sx * job.basis.right + sy * job.basis.up);
  }
  const glm::dvec3 di = dw * job.inv_spacing;
  Ray r;
  for (int a = 0; a < 3; ++a) {
    r.e[a] = float(eye[a]);
    r.d[a] = float(di[a]);
    r.dw[a] = float(dw[a]);
  }
  const FrameConstants& f = job.f;
  double tmin = 0.0, tmax = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double e = r.e[a], d = r.d[a];
    if (d == 0.0) {
      if (!(e > f.lo[a] && e < f.hi[a])) return r;
      continue;
    }
    const double inv = 1.0 / d;
    double t1 = (f.lo[a] - e) * inv, t2 = (f.hi[a] - e) * inv;
    if (t1 > t2) std::swap(t1, t2);
    tmin = std::max(tmin, t1);
    tmax = std::min(tmax, t2);
  }
  settle_indices(f, r, tmin, tmax);
  return r;
}

uint8_t quantise(float v) {
  const float s = v * 255.0f + 0.5f;
  return static_cast<uint8_t>(s <= 0.0f ? 0 : (s >= 255.0f ? 255 : int(s)));
}

void write_pixel(const FrameJob& job, int x, int y, const RayResult& res, RayStats& st) {
  const size_t pix = size_t(y) * size_t(job.width) + size_t(x);
  uint8_t* out = job.image->pixel(x, y);
  bool finite = true;
  for (float v : res.rgba) finite = finite && std::isfinite(v);
  if (finite) {
    for (int c = 0; c < 4; ++c) out[c] = quantise(res.rgba[c]);
  } else {
    ++st.nonfinite;
  }
  if (job.iterations) job.iterations[pix] = res.iterations;
  if (job.first_dense) job.first_dense[pix] = res.first_dense;
}

// write_pixel for the rays of a batch: the same quantisation (v * 255 + 0.5, 0 at or below 0, 255
// at or above 255, else truncated; single precision, no fused multiply-add) in SIMD lanes of the
// build's static target, four channels packed into one word, then one 32-bit store per pixel.
void write_batch(const FrameJob& job, const WalkBatch& b, const int32_t* px, const int32_t* py,
                 RayStats& st) {
  namespace hn = hwy::HWY_NAMESPACE;
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const size_t lanes = hn::Lanes(df);
  alignas(64) int32_t word[kWalkBatch];
  alignas(64) int32_t finite[kWalkBatch];
  const float* const channel[4] = {b.r, b.g, b.b, b.a};
  const auto scale = hn::Set(df, 255.0f), half = hn::Set(df, 0.5f);
  const auto lo = hn::Zero(df), hi = hn::Set(df, 255.0f);
  for (size_t k = 0; k < size_t(b.n); k += lanes) {
    auto w = hn::Zero(di);
    auto ok = hn::FirstN(df, lanes);
    for (int c = 0; c < 4; ++c) {
      const auto v = hn::Load(df, channel[c] + k);
      ok = hn::And(ok, hn::IsFinite(v));
      // Clamping first leaves (0, 255) to the truncation, as quantise() does; s <= 0 gives +-0.
      const auto q = hn::ConvertTo(di, hn::Min(hn::Max(hn::Add(hn::Mul(v, scale), half), lo), hi));
      // Image::rgba holds r, g, b, a at increasing addresses.
      const int shift = std::endian::native == std::endian::little ? 8 * c : 24 - 8 * c;
      w = hn::Or(w, hn::ShiftLeftSame(q, shift));
    }
    hn::Store(w, di, word + k);
    hn::Store(hn::VecFromMask(di, hn::RebindMask(di, ok)), di, finite + k);
  }
  uint8_t* const rgba = job.image->rgba.data();
  for (int k = 0; k < b.n; ++k) {
    const size_t pix = size_t(py[k]) * size_t(job.width) + size_t(px[k]);
    if (finite[k]) {
      std::memcpy(rgba + 4 * pix, &word[k], 4);
    } else {
      ++st.nonfinite;
    }
    if (job.iterations) job.iterations[pix] = uint32_t(b.iterations[k]);
    if (job.first_dense) job.first_dense[pix] = b.first_dense[k];
  }
}

// RayStats::add_ray for every ray of a batch, as sums over the batch (the counts are integers,
// so their order does not matter): the compiler vectorises the counts' loop, and the hit
// distance's loop tests the power-of-two scale once, not per ray.
void count_batch(const FrameJob& job, const WalkBatch& b, RayStats& st) {
  const int n = b.n;
  uint64_t iterations = 0, samples = 0, shaded = 0, leaps = 0, ds_leaps = 0, skipped = 0;
  uint64_t terminated = 0, hit = 0;
  for (int k = 0; k < n; ++k) {
    iterations += uint32_t(b.iterations[k]);
    samples += uint32_t(b.samples[k]);
    shaded += uint32_t(b.shaded[k]);
    leaps += uint32_t(b.leaps[k]);
    ds_leaps += uint32_t(b.ds_leaps[k]);
    skipped += uint32_t(b.skipped[k]);
    terminated += b.terminated[k] != 0 ? 1 : 0;
    hit += b.hit[k] != 0 ? 1 : 0;
  }
  st.rays += uint64_t(n);
  st.iterations += iterations;
  st.samples += samples;
  st.shaded += shaded;
  st.leaps += leaps;
  st.ds_leaps += ds_leaps;
  st.skipped += skipped;
  st.terminated_early += terminated;
  st.rays_hit += hit;
  uint64_t distance = 0;
  if (job.hit_scale > 0.0) {
    // A ray without a hit adds the count of distance 0, which is 0.
    for (int k = 0; k < n; ++k) {
      const float t = b.hit[k] != 0 ? b.hit_t[k] : 0.0f;
      distance += RayStats::hit_fixed_scaled(t, job.f.step, job.hit_scale);
    }
  } else {
    for (int k = 0; k < n; ++k) {
      if (b.hit[k]) distance += RayStats::hit_fixed(b.hit_t[k], job.f.step);
    }
  }
  st.hit_distance_fixed += distance;
}

// A task's rays through packet_walk, kWalkBatch at a time: set up in lanes (ray_directions, with
// settle_indices for the rare ray it leaves), walked in lanes, then written and counted here as
// RayWalker::result does.
template <Shading S, Gradient G, bool kErt, bool kLossless>
void walk_task(const FrameJob& job, const PixelSet& ps, RayStats& st) {
  const float* eye = job.rays.eye;
  WalkBatch b;
  alignas(64) int32_t px[kWalkBatch] = {}, py[kWalkBatch] = {};
  alignas(64) double sx[kWalkBatch], sy[kWalkBatch];
  alignas(64) double tmin[kWalkBatch], tmax[kWalkBatch];
  alignas(64) int32_t settled[kWalkBatch];
  int next_x = ps.x0, next_y = ps.y0;
  while (next_y < ps.y1 && next_x < ps.x1) {
    b.n = 0;
    while (b.n < kWalkBatch && next_y < ps.y1 && next_x < ps.x1) {
      const int k = b.n++;
      px[k] = next_x;
      py[k] = next_y;
      sx[k] = job.screen_x[next_x];
      sy[k] = job.screen_y[next_y];
      next_x += ps.step_x;
      if (next_x >= ps.x1) {
        next_x = ps.x0;
        next_y += ps.step_y;
      }
    }
    // ray_directions reads whole vectors of 8: the lanes past n get the pixels px and py hold
    // there, as when it read px and py.
    for (int k = b.n; k < (b.n + 7) / 8 * 8; ++k) {
      sx[k] = job.screen_x[px[k]];
      sy[k] = job.screen_y[py[k]];
    }
    ray_directions(job.rays, sx, sy, b.n, b, tmin, tmax, settled);
    for (int k = 0; k < b.n; ++k) {
      if (!settled[k]) {
        Ray ray;
        for (int a = 0; a < 3; ++a) ray.e[a] = eye[a];
        ray.d[0] = b.dx[k];
        ray.d[1] = b.dy[k];
        ray.d[2] = b.dz[k];
        settle_indices(job.f, ray, tmin[k], tmax[k]);
        b.i0[k] = ray.i0;
        b.i1[k] = ray.i1;
      }
      if (job.start_after) {
        const int start = job.start_after[size_t(py[k]) * size_t(job.width) + size_t(px[k])];
        b.i0[k] = std::max(b.i0[k], start < 0 ? b.i1[k] + 1 : start);
      }
    }
    // The leap iterations up to each ray's first sample run first, in the cheaper leap kernel: a
    // walk lane pays for gathering a sample whether or not its own ray samples. The leap kernel
    // leaves its counts in the batch, and the walk adds its own to them (b.iterations is scratch
    // here). The batch's unused tail is a whole number of empty rays.
    if constexpr (kLossless) {
      const int padded = (b.n + kPacketRays - 1) / kPacketRays * kPacketRays;
      for (int k = b.n; k < padded; ++k) {
        b.i0[k] = 1;
        b.i1[k] = 0;
      }
      LeapRays lr{&eye[0], &eye[1],    &eye[2],   b.dx,      b.dy,           b.dz,
                  b.inv_x, b.inv_y,    b.inv_z,   b.i0,      b.i1,           b.iterations,
                  b.leaps, b.ds_leaps, b.samples, b.skipped, size_t(padded), true};
      lr.trips = &st.leap_trips;
      leap_packet(job.f, lr);
    } else {
      std::fill_n(b.leaps, b.n, 0);
      std::fill_n(b.ds_leaps, b.n, 0);
      std::fill_n(b.samples, b.n, 0);
      std::fill_n(b.skipped, b.n, 0);
    }
    packet_walk(job.f, eye, S, kErt, kLossless, b);
    st.trips += b.trips;
    st.trips_open += b.trips_open;
    st.trips_dense += b.trips_dense;
    st.trips_shade += b.trips_shade;
    st.corner_vectors += b.corner_vectors;
    count_batch(job, b, st);
    write_batch(job, b, px, py, st);
  }
}

template <Shading S, Gradient G, LeapMode M, bool kErt, bool kPlain>
void render_task(const FrameJob& job, const PixelSet& ps, RayStats& st) {
  using Walker = HWY_NAMESPACE::RayWalker<S, G, M, kErt, kPlain>;
  int next_x = ps.x0, next_y = ps.y0;
  // Starts the next pixel of the set on lane w; false when the set is exhausted.
  const auto launch = [&](Walker& w, int* px, int* py) {
    if (next_y >= ps.y1 || next_x >= ps.x1) return false;
    *px = next_x;
    *py = next_y;
    next_x += ps.step_x;
    if (next_x >= ps.x1) {
      next_x = ps.x0;
      next_y += ps.step_y;
    }
    Ray ray = make_ray(job, *px, *py);
    if (job.start_after) {
      const int start = job.start_after[size_t(*py) * size_t(job.width) + size_t(*px)];
      ray.i0 = std::max(ray.i0, start < 0 ? ray.i1 + 1 : start);
    }
    w.start(job.f, ray);
    return true;
  };
  if constexpr ((M == LeapMode::kLossless || (M == LeapMode::kPure && !kPlain)) &&
                (G == Gradient::kCentral || S == Shading::kNone)) {
    if (job.walk) {
      walk_task<S, G, kErt, M == LeapMode::kLossless>(job, ps, st);
      return;
    }
  }
  if constexpr (M == LeapMode::kLossless) {
    if (job.packets) {
      // Each ray's leaps up to the wall in SIMD lanes, then its samples (and any later leaps,
      // after it grazes the wall) in the scalar walker.
      Walker w[kPacketRays];
      int px[kPacketRays], py[kPacketRays];
      LeapPacket p;
      for (;;) {
        int n = 0;
        while (n < kPacketRays && launch(w[n], &px[n], &py[n])) ++n;
        if (n == 0) break;
        for (int k = 0; k < kPacketRays; ++k) {
          const bool used = k < n;
          const Ray& r = w[used ? k : 0].ray();
          p.ex[k] = r.e[0];
          p.ey[k] = r.e[1];
          p.ez[k] = r.e[2];
          p.dx[k] = r.d[0];
          p.dy[k] = r.d[1];
          p.dz[k] = r.d[2];
          const float* inv = w[used ? k : 0].inv_axis_advance();
          p.inv_x[k] = inv[0];
          p.inv_y[k] = inv[1];
          p.inv_z[k] = inv[2];
          p.i[k] = used ? w[k].next_index() : 1;
          p.i1[k] = used ? r.i1 : 0;
        }
        leap_packet(job.f, p);
        for (int k = 0; k < n; ++k) {
          w[k].resume(p.i[k], uint32_t(p.leaps[k]), uint32_t(p.ds_leaps[k]), uint32_t(p.samples[k]),
                      uint64_t(p.skipped[k]));
          while (w[k].step(job.f)) {
          }
          write_pixel(job, px[k], py[k], w[k].result(job.f, st), st);
        }
      }
      return;
    }
  }
  if (job.lanes == 1) {
    Walker w;
    int x, y;
    while (launch(w, &x, &y)) {
      while (w.step(job.f)) {
      }
      write_pixel(job, x, y, w.result(job.f, st), st);
    }
    return;
  }
  const int n = job.lanes;
  Walker lanes[kMaxLanes];
  int lx[kMaxLanes], ly[kMaxLanes];
  bool busy[kMaxLanes];
  int active = 0;
  for (int k = 0; k < n; ++k) {
    busy[k] = launch(lanes[k], &lx[k], &ly[k]);
    active += busy[k] ? 1 : 0;
  }
  while (active > 0) {
    for (int k = 0; k < n; ++k) {
      if (!busy[k] || lanes[k].step(job.f)) continue;
      write_pixel(job, lx[k], ly[k], lanes[k].result(job.f, st), st);
      if (!launch(lanes[k], &lx[k], &ly[k])) {
        busy[k] = false;
        --active;
      }
    }
  }
}

using TaskFn = void (*)(const FrameJob&, const PixelSet&, RayStats&);

template <Shading S, Gradient G, LeapMode M, bool kPlain = false>
TaskFn pick_ert(bool ert) {
  return ert ? &render_task<S, G, M, true, kPlain> : &render_task<S, G, M, false, kPlain>;
}
template <Shading S, Gradient G>
TaskFn pick_mode(LeapMode m, bool ert, bool occupancy) {
  switch (m) {
    case LeapMode::kZbuffer:  // pure sampling from a per-ray start (job.start_after)
    case LeapMode::kPure:
      return occupancy ? pick_ert<S, G, LeapMode::kPure>(ert)
                       : pick_ert<S, G, LeapMode::kPure, true>(ert);
    case LeapMode::kLossless:
      return pick_ert<S, G, LeapMode::kLossless>(ert);
    case LeapMode::kPaper:
      return pick_ert<S, G, LeapMode::kPaper>(ert);
  }
  throw std::logic_error("software: unknown leap mode");
}
template <Shading S>
TaskFn pick_gradient(Gradient g, LeapMode m, bool ert, bool occupancy) {
  // Sobel reads the same lanes as central (they hold the smoothed differences).
  return g != Gradient::kCell ? pick_mode<S, Gradient::kCentral>(m, ert, occupancy)
                              : pick_mode<S, Gradient::kCell>(m, ert, occupancy);
}
// One choice per frame; the loop below it has no test for a disabled effect.
TaskFn pick_kernel(Shading s, Gradient g, LeapMode m, bool ert, bool occupancy) {
  switch (s) {
    // Without shading no gradient is computed, so one gradient variant suffices.
    case Shading::kNone:
      return pick_mode<Shading::kNone, Gradient::kCentral>(m, ert, occupancy);
    case Shading::kDiffuse:
      return pick_gradient<Shading::kDiffuse>(g, m, ert, occupancy);
    case Shading::kPhong:
      return pick_gradient<Shading::kPhong>(g, m, ert, occupancy);
  }
  throw std::logic_error("software: unknown shading");
}

}  // namespace

std::vector<ParamSpec> SoftwareRenderer::params() {
  ParamSpec brick = choice_param("brick", brick_choices(),
                                 "layout=bricks: cells per brick edge (padded_grid.hpp)");
  brick.fallback = std::to_string(1 << kDefaultBrickLog2);
  std::vector<ParamSpec> specs = {
      choice_param("partition", {"tiles", "interleaved"},
                   "how the image is split into tasks: square tiles, or the paper's interleaved "
                   "pixel sets"),
      text_param("tile", "16x16", "partition=tiles: tile size WxH, each in [1, 4096]"),
      text_param("interleave", "4x4",
                 "partition=interleaved: PXxPY pixel sets (4x4: the paper's 16 processors)"),
      int_param("lanes", 1, 1, kMaxLanes, "rays each thread keeps in flight at once"),
      choice_param("packets", {"on", "leap", "off"},
                   "lossless leap in SIMD lanes: whole rays (packet_walk.hpp) where that kernel "
                   "applies and otherwise the leaping iterations (leap_packet.hpp), only the "
                   "leaping iterations, or none"),
      switch_param("occupancy", true, "pure and zbuffer test each cell's maximum first"),
  };
  for (ParamSpec& z : ZbufferOptions::params()) specs.push_back(std::move(z));
  specs.push_back(choice_param("layout", {"rows", "bricks"},
                               "memory order of the padded volume, cell grids and Ds; every "
                               "layout gives the same frame, bit for bit"));
  specs.push_back(std::move(brick));
  specs.push_back(choice_param("cell_distance", {"bricks", "exact"},
                               "the lossless leap's cell distance for a new transparent prefix: "
                               "a lower bound from a brick summary (tens of ms) or exact "
                               "(seconds); same frame, other leap and iteration counts"));
  return specs;
}

std::vector<std::string> SoftwareRenderer::param_names() {
  return leapcast::param_names(params());
}

SoftwareRenderer::SoftwareRenderer(const RendererOptions& options)
    : SoftwareRenderer(options, ParamDict("software", params(), options.params)) {}

SoftwareRenderer::SoftwareRenderer(const RendererOptions& options, const ParamDict& params)
    : partition_(parse_partition(params)),
      lanes_(params.get_int("lanes")),
      packets_(parse_packets(params)),
      occupancy_(params.get_switch("occupancy")),
      brick_log2_(parse_layout(params)),
      zbuffer_options_(ZbufferOptions::from_params(params)),
      arena_(arena_threads(options.threads)),
      tf_(transfer_function_preset("wall")),
      exact_cell_distance_(params.get_choice("cell_distance") == "exact") {
  params.report_unused();
  set_lighting(Lighting{});
}

void SoftwareRenderer::set_volume(std::shared_ptr<const Volume> volume) {
  if (!volume) throw InputError("software: set_volume got no volume");
  volume->validate("software: volume");
  voxels_ = PaddedVolume{};  // the old grids go before the new ones are built
  voxels_ = volume_grids(*volume);
  volume_ = std::move(volume);
  leap_cache_ = LeapCache{};
  padded_ds_source_ = nullptr;
  padded_ds_ = PaddedDistance{};
  cell_dists_.clear();
  cell_distance_kept_ = false;
  cell_bricks_ = CellBricks{};
  first_dense_.clear();
  plan_dirty_ = true;
}

void SoftwareRenderer::set_grid_cache(const std::string& stem,
                                      std::function<void(const std::string&)> note,
                                      uint64_t volume_key) {
  grid_cache_ = stem;
  grid_volume_key_ = volume_key;
  grid_note_ = std::move(note);
}

void SoftwareRenderer::grid_note(const std::string& line) {
  // A deferred field's units are looked for twice when they are rejected: say it once.
  if (line == last_grid_note_) return;
  last_grid_note_ = line;
  if (grid_note_) grid_note_(line);
}

// Only the default grids are kept: row order with central differences, what every one-shot
// render of a scene uses. Bricks and Sobel lanes are built in memory as before.
PaddedVolume SoftwareRenderer::volume_grids(const Volume& volume) {
  volume_source_ = grid_cache_.empty()     ? 0
                   : grid_volume_key_ != 0 ? grid_volume_key_
                                           : volume_content_key(volume);
  grid_volume_key_ = 0;  // it names that one volume only
  if (grid_cache_.empty() || grid_order() != GridOrder::kRows || sobel_records_) {
    return pad_volume(volume, grid_order(), brick_log2_, sobel_records_);
  }
  const PaddedLayout L(volume.dims);
  const GridFileKey rk = GridFileKey::records(volume.dims, volume_source_);
  const GridFileKey ck = GridFileKey::cell_max(volume.dims, volume_source_);
  const std::string rpath = GridFileNames::records(grid_cache_);
  const std::string cpath = GridFileNames::cell_max(grid_cache_);
  std::string why;
  PaddedVolume out;
  out.layout = L;
  out.mapped_records = map_grid_file(rpath, rk, &why);
  if (!why.empty()) grid_note(rpath + ": " + why + "; rebuilding it");
  if (out.mapped_records) {
    out.mapped_cell_max = map_grid_file(cpath, ck, &why);
    if (!why.empty()) grid_note(cpath + ": " + why + "; rebuilding it");
    if (out.mapped_cell_max) return out;
  }
  // Streamed onto the files as prep writes them, then mapped: built in memory they would hold
  // 10 bytes per padded voxel beside the volume. Only a cache that cannot be written gets them
  // built in memory.
  out = PaddedVolume{};
  out.layout = L;
  try {
    write_volume_grid_files(rpath, cpath, volume, volume_source_);
    out.mapped_records = map_grid_file(rpath, rk, &why, false);
    if (out.mapped_records) out.mapped_cell_max = map_grid_file(cpath, ck, &why, false);
    if (out.mapped_cell_max) return out;
    grid_note(rpath + ": " + why + " after writing it; the grids are built in memory");
  } catch (const std::runtime_error& e) {
    grid_note(std::string(e.what()) + "; the grids are not kept");
  }
  out = PaddedVolume{};
  return pad_volume(volume, GridOrder::kRows, brick_log2_, false);
}

PaddedDistance SoftwareRenderer::distance_grid(const DistanceField& field, double unit_mm) {
  if (grid_cache_.empty() || grid_order() != GridOrder::kRows) {
    return pad_distance(field, unit_mm, grid_order(), brick_log2_);
  }
  const PaddedLayout L(field.dims);
  const GridFileKey key = GridFileKey::ds_units(field.dims, field_key(field), unit_mm);
  const std::string path = GridFileNames::ds_units(grid_cache_);
  std::string why;
  PaddedDistance d;
  d.mapped = map_grid_file(path, key, &why);
  if (!why.empty()) grid_note(path + ": " + why + "; rebuilding it");
  if (d.mapped) {
    d.layout = L;
    d.unit_mm = unit_mm;
    d.max_mm = 65535.0 * unit_mm;
    return d;
  }
  if (field.deferred()) return PaddedDistance{};  // the caller loads the field first
  // Streamed and mapped, as the volume's grids (volume_grids).
  try {
    write_ds_units_grid_file(path, field, unit_mm);
    d.mapped = map_grid_file(path, key, &why, false);
    if (d.mapped) {
      d.layout = L;
      d.unit_mm = unit_mm;
      d.max_mm = 65535.0 * unit_mm;
      return d;
    }
    grid_note(path + ": " + why + " after writing it; the grid is built in memory");
  } catch (const std::runtime_error& e) {
    grid_note(std::string(e.what()) + "; the grid is not kept");
  }
  return pad_distance(field, unit_mm, GridOrder::kRows, brick_log2_);
}

GridFileKey SoftwareRenderer::verdict_key(const DistanceField& field) const {
  return GridFileKey::field_check(field.dims, field_key(field), volume_source_);
}

// A deferred field (DistanceField::load) is rendered from the kept Ds units and check verdict
// when both are there for this step; otherwise it is loaded now and handled like any field.
// When they are missing or rejected, the field is loaded just long enough to write both (the
// check and the streamed units, as prep does) and is then rendered from them too: the 4 bytes per
// voxel of float Ds are not held through the rest of the set-up and the frames.
void SoftwareRenderer::resolve_deferred_field() {
  if (effects_.leap == LeapMode::kPure || effects_.leap == LeapMode::kZbuffer) return;
  const double unit = effects_.step_mm / kDsUnitsPerStep;
  if (grid_cache_.empty() || volume_source_ == 0 || grid_order() != GridOrder::kRows) {
    field_ = std::make_shared<const DistanceField>(field_->load());
    return;
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    const std::string path = GridFileNames::field_check(grid_cache_);
    std::string why;
    const auto kept = map_grid_file(path, verdict_key(*field_), &why, attempt == 0);
    if (!why.empty()) grid_note(path + ": " + why + "; checking the field again");
    if (kept && kept->data<KeptFieldCheck>()->ok == 1) {
      PaddedDistance d = distance_grid(*field_, unit);
      if (d.mapped) {
        const KeptFieldCheck& v = *kept->data<KeptFieldCheck>();
        leap_cache_.checked = field_;
        leap_cache_.verdict = FieldCheck{};
        leap_cache_.verdict.ok = true;
        leap_cache_.verdict.lumen_voxels = size_t(v.lumen_voxels);
        leap_cache_.verdict.beyond_margin = size_t(v.beyond_margin);
        leap_cache_.verdict.margin_mm = v.margin_mm;
        leap_cache_.verdict.max_ds_mm = v.max_ds_mm;
        padded_ds_ = std::move(d);
        padded_ds_source_ = field_.get();
        padded_ds_step_ = effects_.step_mm;
        return;
      }
    }
    if (attempt == 1) break;
    auto loaded = std::make_shared<const DistanceField>(field_->load());
    const FieldCheck check = check_distance_field(*loaded, *volume_);
    if (!check.ok || loaded->dims != volume_->dims || field_key(*loaded) != field_key(*field_)) {
      field_ = std::move(loaded);  // planned as any field: the check's verdict comes from there
      return;
    }
    try {
      const KeptFieldCheck v{uint64_t(check.lumen_voxels), uint64_t(check.beyond_margin),
                             check.margin_mm, check.max_ds_mm, 1u};
      write_grid_file(path, verdict_key(*field_), &v);
      if (!map_grid_file(GridFileNames::ds_units(grid_cache_),
                         GridFileKey::ds_units(field_->dims, field_key(*field_), unit), &why)) {
        write_ds_units_grid_file(GridFileNames::ds_units(grid_cache_), *loaded, unit);
      }
    } catch (const std::runtime_error& e) {
      grid_note(std::string(e.what()) + "; the field is held in memory");
      field_ = std::move(loaded);
      return;
    }
  }
  field_ = std::make_shared<const DistanceField>(field_->load());
}

void SoftwareRenderer::keep_verdict() {
  const FieldCheck& v = leap_cache_.verdict;
  if (grid_cache_.empty() || volume_source_ == 0 || !v.ok || plan_.check_ms <= 0.0 ||
      leap_cache_.checked != plan_.field || !plan_.field || plan_.field->deferred()) {
    return;
  }
  const KeptFieldCheck kept{uint64_t(v.lumen_voxels), uint64_t(v.beyond_margin), v.margin_mm,
                            v.max_ds_mm, 1u};
  try {
    write_grid_file(GridFileNames::field_check(grid_cache_), verdict_key(*plan_.field), &kept);
  } catch (const std::runtime_error& e) {
    grid_note(std::string(e.what()) + "; the check's verdict is not kept");
  }
}

void SoftwareRenderer::set_distance_field(std::shared_ptr<const DistanceField> field) {
  if (field) {
    const size_t n = size_t(field->dims.x) * size_t(field->dims.y) * size_t(field->dims.z);
    if (field->dims.x <= 0 || field->dims.y <= 0 || field->dims.z <= 0 ||
        (field->ds_mm.size() != n && !field->deferred())) {
      throw InputError("software: distance field has " + std::to_string(field->ds_mm.size()) +
                       " values for its dimensions");
    }
  }
  field_ = std::move(field);
  plan_dirty_ = true;
}

void SoftwareRenderer::set_transfer_function(const TransferFunction& tf) {
  tf.validate();
  tf_ = tf;
  lut_dirty_ = true;
  plan_dirty_ = true;
}

void SoftwareRenderer::set_lighting(const Lighting& lighting) {
  lighting.validate();
  lighting_ = lighting;
  specular_.resize(kSpecularTable + 1);
  for (int j = 0; j <= kSpecularTable; ++j) {
    specular_[j] =
        float(lighting.specular * std::pow(double(j) / kSpecularTable, lighting.shininess));
  }
}

void SoftwareRenderer::set_effects(const Effects& effects) {
  effects.validate();
  if (effects.step_mm != effects_.step_mm) lut_dirty_ = true;
  // The Sobel lanes are built once per volume when asked for; only the difference lanes change,
  // so cell_max and every cache built from it stay valid.
  const bool sobel = effects.gradient == Gradient::kSobel;
  if (sobel != sobel_records_) {
    sobel_records_ = sobel;
    if (volume_) {
      voxels_.mapped_records.reset();
      voxels_.records = GridVector<VoxelRecord>{};
      voxels_.records = pad_volume(*volume_, grid_order(), brick_log2_, sobel).records;
    }
  }
  effects_ = effects;
  plan_dirty_ = true;
}

void SoftwareRenderer::prepare() {
  if (lut_dirty_) {
    const auto baked = tf_.bake(effects_.step_mm);
    lut_.resize(4097);
    for (int v = 0; v < 4096; ++v) lut_[v] = {baked[v][0], baked[v][1], baked[v][2], baked[v][3]};
    lut_[4096] = lut_[4095];
    // Channel tables for the SIMD walk: one 8-byte read at entry v gives v and v + 1.
    lut_alpha_.assign(lut_.size() + 1, 0.0f);
    lut_blue_.assign(lut_.size() + 1, 0.0f);
    for (size_t v = 0; v < lut_.size(); ++v) {
      lut_alpha_[v] = lut_[v].a;
      lut_blue_[v] = lut_[v].b;
    }
    transparent_max_ = tf_.transparent_up_to() - Volume::kMinHu;
    lut_dirty_ = false;
  }
  plan_.check_ms = 0.0;  // a kept plan checked nothing this frame
  ds_pad_ms_ = 0.0;
  if (plan_dirty_) {
    if (field_ && field_->deferred()) resolve_deferred_field();
    plan_ = plan_leap(effects_, tf_, *volume_, field_, &leap_cache_);
    keep_verdict();
    // Ds is stored in fractions of a step, so a new step re-quantises it.
    if (plan_.mode != LeapMode::kPure &&
        (plan_.field.get() != padded_ds_source_ || padded_ds_step_ != effects_.step_mm)) {
      const auto t0 = std::chrono::steady_clock::now();
      padded_ds_ = PaddedDistance{};
      padded_ds_ = distance_grid(*plan_.field, effects_.step_mm / kDsUnitsPerStep);
      ds_pad_ms_ =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      padded_ds_source_ = plan_.field.get();
      padded_ds_step_ = effects_.step_mm;
    }
    plan_dirty_ = false;
  }
}

Frame SoftwareRenderer::render(const Camera& camera, int width, int height) {
  return render_impl(camera, width, height, nullptr);
}

Frame SoftwareRenderer::render_with_iterations(const Camera& camera, int width, int height,
                                               std::vector<uint32_t>* iterations) {
  return render_impl(camera, width, height, iterations);
}

// The frame's rays and constants: camera, grids, tables, lighting, and whether the SIMD kernels
// take it.
void SoftwareRenderer::set_up_job(const Camera& camera, const CameraBasis& basis, int width,
                                  int height, FrameJob& job) const {
  const Volume& vol = *volume_;
  job.basis = basis;
  job.lanes = lanes_;
  const bool simd = lanes_ == 1 && voxels_.layout.size() < kPacketMaxCells;
  job.packets = simd && packets_ != Packets::kOff;
  job.width = width;
  job.height = height;
  job.inv_spacing = 1.0 / vol.spacing_mm;
  job.eye_index = vol.index_of_world(camera.position) + glm::dvec3(kPad);
  if (basis.ortho) {
    if (effects_.leap == LeapMode::kZbuffer) {
      throw InputError("software: method 'zbuffer' needs a perspective camera");
    }
    job.ortho_right = basis.half_height_mm * basis.right * job.inv_spacing;
    job.ortho_up = basis.half_height_mm * basis.up * job.inv_spacing;
  }

  FrameConstants& f = job.f;
  f.vox = voxels_.record_data();
  f.cell_max = voxels_.cell_max_data();
  f.grid = voxels_.layout.address;
  f.lut = lut_.data();
  f.lut_alpha = lut_alpha_.data();
  f.lut_blue = lut_blue_.data();
  f.transparent_max = transparent_max_;
  f.step = float(effects_.step_mm);
  f.inv_step = float(1.0 / effects_.step_mm);
  for (int a = 0; a < 3; ++a) {
    f.lo[a] = float(kPad - 1);
    f.hi[a] = float(vol.dims[a] + kPad);
    f.grad_scale[a] =
        float(effects_.gradient == Gradient::kCentral ? 0.5 / vol.spacing_mm[a]
              : effects_.gradient == Gradient::kSobel ? 0.5 / (kSobelLaneScale * vol.spacing_mm[a])
                                                      : 1.0 / vol.spacing_mm[a]);
  }
  f.ka = float(lighting_.ambient);
  f.kd = float(lighting_.diffuse);
  f.specular = specular_.data();
  f.ert = float(effects_.early_termination);
  f.inv_mean_spacing = float(3.0 / (vol.spacing_mm.x + vol.spacing_mm.y + vol.spacing_mm.z));

  const LeapMode mode = plan_.mode;
  // Whole rays in lanes: leap and cell-test pure (also zbuffer's rays) with the central gradient,
  // or unshaded; render_task picks the same kernels at compile time.
  // packet_walk's lanes share one eye, so orthographic rays take the per-ray kernels.
  job.walk = simd && packets_ == Packets::kOn && !basis.ortho &&
             (mode == LeapMode::kLossless || (mode == LeapMode::kPure && occupancy_)) &&
             (effects_.gradient != Gradient::kCell || effects_.shading == Shading::kNone);
  if (!job.walk) return;
  RaySetup& rs = job.rays;
  for (int a = 0; a < 3; ++a) {
    rs.forward[a] = basis.forward[a];
    rs.right[a] = basis.right[a];
    rs.up[a] = basis.up[a];
    rs.inv_spacing[a] = job.inv_spacing[a];
    rs.eye[a] = float(job.eye_index[a]);  // as make_ray stores it
    rs.lo[a] = f.lo[a];
    rs.hi[a] = f.hi[a];
  }
  rs.step = f.step;
  rs.max_index = f.max_index;
}

// The walk's per-column and per-row screen coordinates (make_ray's, see detail::screen_x), and
// its exact hit-distance scale.
void SoftwareRenderer::set_up_screen(const CameraBasis& basis, int width, int height,
                                     FrameJob& job) {
  const double aspect = double(width) / double(height);
  screen_x_.resize(size_t(width));
  screen_y_.resize(size_t(height));
  for (int x = 0; x < width; ++x) {
    screen_x_[size_t(x)] = detail::screen_x(x, width, basis.tan_half_fov, aspect);
  }
  for (int y = 0; y < height; ++y) {
    screen_y_[size_t(y)] = detail::screen_y(y, height, basis.tan_half_fov);
  }
  job.screen_x = screen_x_.data();
  job.screen_y = screen_y_.data();
  job.hit_scale = RayStats::exact_hit_scale(job.f.step);
}

// The leap's constants: Ds and its margin, and for the lossless leap the cell distance of the
// frame's transparent prefix.
void SoftwareRenderer::set_up_leap(FrameJob& job, int width, int height, LeapTimes& times) {
  const Volume& vol = *volume_;
  FrameConstants& f = job.f;
  f.ds = padded_ds_.units_data();
  f.ds_unit = float(padded_ds_.unit_mm);
  // Float positions stray from the exact p_i by a few ulps of the largest coordinate involved
  // (the leap arithmetic itself is exact integer): 16 ulps of everything covers it.
  const double h = glm::length(vol.spacing_mm);
  const double max_sp = std::max({vol.spacing_mm.x, vol.spacing_mm.y, vol.spacing_mm.z});
  // An orthographic ray starts up to |ortho_right|*W/H + |ortho_up| from the eye.
  const double aspect = double(width) / double(height);
  const glm::dvec3 reach = glm::abs(job.ortho_right) * aspect + glm::abs(job.ortho_up);
  const double coord =
      std::max({std::fabs(job.eye_index.x) + reach.x, std::fabs(job.eye_index.y) + reach.y,
                std::fabs(job.eye_index.z) + reach.z}) +
      double(std::max({voxels_.layout.padded.x, voxels_.layout.padded.y, voxels_.layout.padded.z}));
  const double allowance =
      16.0 * double(FLT_EPSILON) * (coord * max_sp * std::sqrt(3.0) + padded_ds_.max_mm + h);
  f.margin_units = int(std::ceil((1.5 * h + allowance) / padded_ds_.unit_mm));
  if (plan_.mode != LeapMode::kLossless) return;
  f.cell_dist = frame_cell_distance(times);
  // The same ulps, on a difference of two positions in index units, plus 1/256 cell for the
  // float rounding of the leap length computed from it.
  f.cell_slack = float(1.0 / 256.0 + 16.0 * double(FLT_EPSILON) * coord);
}

// The cell distance of the current transparent prefix, from the cache or built now.
const uint8_t* SoftwareRenderer::frame_cell_distance(LeapTimes& times) {
  auto hit = std::find_if(cell_dists_.begin(), cell_dists_.end(), [&](const CellDistance& c) {
    return c.transparent_max == transparent_max_;
  });
  if (hit == cell_dists_.end()) {
    const auto t0 = std::chrono::steady_clock::now();
    const size_t keep = exact_cell_distance_ ? kCellDistanceCache : 1;
    CellDistance next;
    if (cell_dists_.size() >= keep) {
      next = std::move(cell_dists_.back());
      cell_dists_.pop_back();
    }
    next.transparent_max = transparent_max_;
    next.mapped.reset();
    // The first prefix of a volume with mapped grids is kept in the grid cache too.
    const bool kept = voxels_.mapped_records && !cell_distance_kept_;
    cell_distance_kept_ = true;
    const GridFileKey key = GridFileKey::cell_distance(voxels_.layout.dims, volume_source_,
                                                       transparent_max_, exact_cell_distance_);
    const std::string path =
        GridFileNames::cell_distance(grid_cache_, transparent_max_, exact_cell_distance_);
    if (kept) {
      std::string why;
      next.mapped = map_grid_file(path, key, &why);
      if (!why.empty()) grid_note(path + ": " + why + "; rebuilding it");
      if (next.mapped) mark_grid_file_used(path);  // for evict_cell_distance_files
    }
    if (next.mapped) {
      next.field = GridVector<uint8_t>{};
    } else if (exact_cell_distance_) {
      next.field = cell_distance(voxels_, transparent_max_);
    } else {
      arena_.execute([&] {
        if (cell_bricks_.lo.empty()) {
          const auto b0 = std::chrono::steady_clock::now();
          cell_bricks_ = cell_bricks(voxels_);
          times.cell_bricks_ms =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - b0)
                  .count();
        }
        cell_distance_bricks(voxels_, cell_bricks_, transparent_max_, &next.field);
      });
    }
    if (kept && !next.mapped) {
      try {
        write_grid_file(path, key, next.field.data());
        evict_cell_distance_files(grid_cache_);
      } catch (const std::runtime_error& e) {
        grid_note(std::string(e.what()) + "; the grid is not kept");
      }
    }
    cell_dists_.push_back(std::move(next));
    times.cell_dist_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    times.cell_dist_built = true;
    hit = cell_dists_.end() - 1;
  }
  std::rotate(cell_dists_.begin(), hit, hit + 1);
  return cell_dists_.front().data();
}

// The frame's counters, beside the counts every backend keeps.
void SoftwareRenderer::fill_stats(const FrameJob& job, const RayStats& total, const LeapTimes& lt,
                                  const ZbufferTimes& zt, bool reused, size_t tasks,
                                  FrameStats& st) const {
  describe_plan(st, name(), plan_);
  st.counts() = total.counts();
  st.empty_vox_sum = double(total.hit_distance_fixed) / 65536.0 * effects_.step_mm *
                     double(job.f.inv_mean_spacing);
  st.counters["nonfinite_pixels"] = double(total.nonfinite);
  st.counters["skipped_samples"] = double(total.skipped);
  st.counters["ds_leaps"] = double(total.ds_leaps);
  st.counters["biopsy_reused"] = reused ? 1.0 : 0.0;
  st.counters["tasks"] = double(tasks);
  st.counters["cell_distance_ms"] = lt.cell_dist_ms;
  st.counters["cell_distance_built"] = lt.cell_dist_built ? 1.0 : 0.0;
  st.counters["cell_bricks_ms"] = lt.cell_bricks_ms;
  st.counters["ds_pad_ms"] = ds_pad_ms_;
  // 1 where the grid came mapped from the grid cache (set_grid_cache) instead of being built.
  st.counters["grid_cache_volume"] = voxels_.mapped_records ? 1.0 : 0.0;
  st.counters["grid_cache_ds"] = padded_ds_.mapped ? 1.0 : 0.0;
  st.counters["leap_packets"] = plan_.mode == LeapMode::kLossless && job.packets ? 1.0 : 0.0;
  st.counters["walk_packets"] = job.walk ? 1.0 : 0.0;
  st.counters["occupancy_test"] = occupancy_ ? 1.0 : 0.0;
  if (job.walk) {
    st.counters["walk.leap_trips"] = double(total.leap_trips);
    st.counters["walk.trips"] = double(total.trips);
    st.counters["walk.trips_open"] = double(total.trips_open);
    st.counters["walk.trips_dense"] = double(total.trips_dense);
    st.counters["walk.trips_shade"] = double(total.trips_shade);
    st.counters["walk.corner_vectors"] = double(total.corner_vectors);
    st.counters["walk.lanes"] = double(packet_walk_lanes());
  }
  if (effects_.leap == LeapMode::kZbuffer) {
    st.method = "zbuffer";
    st.counters["zbuffer_mesh_ms"] = zt.mesh_ms;
    st.counters["zbuffer_raster_ms"] = zt.raster_ms;
    st.counters["zbuffer_mesh_built"] = zt.mesh_built ? 1.0 : 0.0;
    st.counters["zbuffer_triangles"] = double(zt.triangles);
  }
}

Frame SoftwareRenderer::render_impl(const Camera& camera, int width, int height,
                                    std::vector<uint32_t>* iterations) {
  const auto t_start = std::chrono::steady_clock::now();
  if (!volume_) throw std::logic_error("software: render() called before set_volume()");
  if (width < 1 || width > kMaxImageSide || height < 1 || height > kMaxImageSide) {
    const std::string m = std::to_string(kMaxImageSide);
    throw InputError("software: image size must be in [1, " + m + "] x [1, " + m + "], got " +
                     std::to_string(width) + "x" + std::to_string(height));
  }
  const CameraBasis basis = camera_basis(camera);  // validates
  prepare();

  FrameJob job;
  set_up_job(camera, basis, width, height, job);
  if (job.walk) set_up_screen(basis, width, height, job);
  const LeapMode mode = plan_.mode;
  LeapTimes leap_times;
  if (mode != LeapMode::kPure) set_up_leap(job, width, height, leap_times);

  // Biopsy reuse is lossless when the rays are the same and every value the previous TF kept
  // transparent is still transparent.
  const bool reuse_wanted = effects_.biopsy_reuse && mode != LeapMode::kPaper;
  const size_t npix = size_t(width) * size_t(height);
  bool reused = false;
  if (reuse_wanted) {
    const ReuseKey& k = reuse_key_;
    reused = first_dense_.size() == npix && k.width == width && k.height == height &&
             k.step_mm == effects_.step_mm && k.volume == volume_.get() && k.camera == camera &&
             transparent_max_ >= k.transparent_max;
  }
  // The previous frame's spare buffer, so that a stream of frames does not allocate it anew.
  std::vector<int> next_first_dense = std::move(first_dense_spare_);
  if (reuse_wanted) {
    next_first_dense.assign(npix, -1);
    job.first_dense = next_first_dense.data();
    if (reused) job.start_after = first_dense_.data();
  }
  // The paper's Z-buffer comparator: each ray starts at its pixel's rasterised surface depth.
  std::vector<int> zbuffer_start;
  ZbufferTimes zt;
  if (effects_.leap == LeapMode::kZbuffer) {
    arena_.execute([&] {
      zbuffer_start =
          zbuffer_.start_indices(volume_, transparent_max_, camera, width, height, effects_.step_mm,
                                 zbuffer_options_, job.start_after, &zt);
    });
    job.start_after = zbuffer_start.data();
  }

  Frame frame;
  frame.image = Image(width, height);
  job.image = &frame.image;
  if (iterations) {
    iterations->assign(npix, 0);
    job.iterations = iterations->data();
  }

  const bool ert = effects_.early_termination < 1.0;
  const TaskFn kernel = pick_kernel(effects_.shading, effects_.gradient, mode, ert, occupancy_);
  if (width != tasks_width_ || height != tasks_height_) {
    tasks_ = partition_image(partition_, width, height);
    tasks_width_ = width;
    tasks_height_ = height;
  }
  const std::vector<PixelSet>& tasks = tasks_;
  std::vector<RayStats>& task_stats = task_stats_;
  task_stats.assign(tasks.size(), RayStats{});
  arena_.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size(), 1),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t t = r.begin(); t < r.end(); ++t) {
                          kernel(job, tasks[t], task_stats[t]);
                        }
                      });
  });
  RayStats total;
  for (const RayStats& s : task_stats) total += s;

  if (reuse_wanted) {
    first_dense_spare_ = std::move(first_dense_);
    first_dense_ = std::move(next_first_dense);
    reuse_key_ = {camera, width, height, effects_.step_mm, volume_.get(), transparent_max_};
  }
  fill_stats(job, total, leap_times, zt, reused, tasks.size(), frame.stats);
  frame.stats.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return frame;
}

}  // namespace leapcast::software

namespace leapcast {

std::unique_ptr<Renderer> make_software_renderer(const RendererOptions& options) {
  return std::make_unique<software::SoftwareRenderer>(options);
}

std::vector<ParamSpec> software_params() {
  return software::SoftwareRenderer::params();
}

}  // namespace leapcast
