// What every ray kernel of the software backend shares: the frame constants, rays and their counts,
// and the one-ray memory reads (trilinear4, the cell gradient, the paper's interpolated Ds). The
// walk itself is walk_step-inl.h.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

#include "leapcast/lighting.hpp"
#include "leapcast/stats.hpp"
#include "padded_grid.hpp"

namespace leapcast::software {

struct LutEntry {
  float r, g, b, a;
};

// Everything a ray reads that stays fixed during a frame. Positions are in padded index space
// (volume voxel (0, 0, 0) sits at kPad), distances along rays in mm.
struct FrameConstants {
  const VoxelRecord* vox = nullptr;  // padded volume: value and central differences
  const uint16_t* cell_max = nullptr;
  const uint16_t* ds = nullptr;   // padded quantised Ds (leap and paper modes only)
  GridAddress grid;               // of all padded grids (same layout)
  const LutEntry* lut = nullptr;  // 4097 entries; the last repeats 4095 so s = 4095 needs no test
  // The LUT's alpha and blue channels as float tables with one entry of padding (SIMD walk).
  const float* lut_alpha = nullptr;
  const float* lut_blue = nullptr;
  int transparent_max = -1;  // every LUT entry <= this value has alpha exactly 0
  float step = 0.25f, inv_step = 4.0f;
  float ds_unit = 0.0f;  // mm per stored Ds unit (step / kDsUnitsPerStep)
  int margin_units = 0;  // lossless leap: the safety margin (1.5 |h| + rounding allowance), in
                         // Ds units rounded up
  // Lossless leap: chessboard distance in cells to the nearest non-transparent cell (padded
  // layout, see cell_distance()), and the float error allowance on a position difference, cells.
  const uint8_t* cell_dist = nullptr;
  float cell_slack = 1.0f;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // the open support box
  float grad_scale[3] = {1, 1, 1};             // central: 1 / (2 spacing_a), cell: 1 / spacing_a
  float ka = 0, kd = 0;
  const float* specular = nullptr;  // kSpecularTable + 1 entries of ks * c^shininess, c in [0, 1]
  float ert = 1.0f;
  float inv_mean_spacing = 1.0f;
  int max_index = 1 << 24;  // beyond this float(i) is no longer exact; such samples are not taken
};

inline constexpr int kSpecularTable = 4096;
inline constexpr int kDsUnitsPerStepLog2 = 7;
inline constexpr int kDsUnitsPerStep = 1 << kDsUnitsPerStepLog2;

struct Ray {
  float e[3];   // eye, padded index space
  float d[3];   // direction in index units per mm of travel
  float dw[3];  // unit world direction (for shading)
  int i0 = 0, i1 = -1;
};

// Per task; reduced in task order after the frame. The counts every backend keeps are the
// RayCounts base; the rest are this backend's own.
struct RayStats : RayCounts {
  uint64_t nonfinite = 0;
  uint64_t skipped = 0;   // sample positions passed over by leaps (inside the ray's index range)
  uint64_t ds_leaps = 0;  // lossless leaps that Ds made longer than the cell distance allowed
  // Sum of the eye-to-first-hit distances in 1/65536 steps.
  uint64_t hit_distance_fixed = 0;
  // The packet walk's vector iterations (WalkBatch::trips and its subsets: one is one step of all
  // its SIMD lanes at once); zero for scalar walks.
  uint64_t trips = 0, trips_open = 0, trips_dense = 0, trips_shade = 0;
  uint64_t corner_vectors = 0;  // the walk's corner gathers, in vectors of eight corners
  uint64_t leap_trips = 0;      // the leap kernel's vector iterations before the walk (leap_packet)

  // One finished ray's counts (hit_t: distance from the eye to its first shaded sample, mm).
  void add_ray(uint32_t ray_iterations, uint32_t ray_samples, uint32_t ray_shaded,
               uint32_t ray_leaps, uint32_t ray_ds_leaps, uint64_t ray_skipped, bool terminated,
               bool hit, float hit_t, float step) {
    RayCounts::add_ray(ray_iterations, ray_samples, ray_shaded, ray_leaps, terminated, hit);
    skipped += ray_skipped;
    ds_leaps += ray_ds_leaps;
    if (hit) hit_distance_fixed += hit_fixed(hit_t, step);
  }

  // A hit distance in fixed point of 1/65536 step, so that the sum is exact and independent of
  // the order in which rays finish. hit_t >= 0, so adding 0.5 and truncating rounds like llround,
  // without its libm call.
  static uint64_t hit_fixed(float hit_t, float step) {
    return uint64_t(double(hit_t) / double(step) * 65536.0 + 0.5);
  }
  // 65536 / step if step is a power of two, else 0. Then hit_fixed's division and its scaling by
  // 65536 are exact in double (a float times a power of two stays far inside double's range), so
  // double(hit_t) * scale is the same double and hit_fixed_scaled the same count, without the
  // division (the frame's steps are usually 2^-k mm).
  static double exact_hit_scale(float step) {
    int e = 0;
    return step > 0.0f && std::frexp(step, &e) == 0.5f ? 65536.0 / double(step) : 0.0;
  }
  static uint64_t hit_fixed_scaled(float hit_t, float step, double scale) {
    return scale > 0.0 ? uint64_t(double(hit_t) * scale + 0.5) : hit_fixed(hit_t, step);
  }

  RayStats& operator+=(const RayStats& o) {
    RayCounts::operator+=(o);
    nonfinite += o.nonfinite;
    skipped += o.skipped;
    ds_leaps += o.ds_leaps;
    hit_distance_fixed += o.hit_distance_fixed;
    trips += o.trips;
    trips_open += o.trips_open;
    trips_dense += o.trips_dense;
    trips_shade += o.trips_shade;
    corner_vectors += o.corner_vectors;
    leap_trips += o.leap_trips;
    return *this;
  }
};

struct RayResult {
  float rgba[4] = {0, 0, 0, 0};
  uint32_t iterations = 0;
  // The index of the first sample whose cell reaches a possibly visible voxel (-1 if none); a
  // later frame with the same rays and a TF at least as transparent may start there.
  int first_dense = -1;
};

namespace detail {

// make_ray's screen coordinates (perspective) of pixel column x and row y, written once: the
// SIMD ray set-up takes them from per-column and per-row tables of these values, so its rays are
// make_ray's, bit for bit.
inline double screen_x(int x, int width, double tan_half_fov, double aspect) {
  return (2.0 * (x + 0.5) / width - 1.0) * tan_half_fov * aspect;
}
inline double screen_y(int y, int height, double tan_half_fov) {
  return (1.0 - 2.0 * (y + 0.5) / height) * tan_half_fov;
}

// Sample position i: p_i = eye + (i * step) * d, evaluated the same way by every method so that
// leap and pure see bit-identical positions.
inline void position(const Ray& r, float t, float q[3]) {
  q[0] = r.e[0] + t * r.d[0];
  q[1] = r.e[1] + t * r.d[1];
  q[2] = r.e[2] + t * r.d[2];
}

inline float lerp(float a, float b, float t) {
  return a + t * (b - a);
}

// Trilinear interpolation of the cell whose lowest corner is c, of all four record lanes at once:
// out = {value, s(p + e_x) - s(p - e_x), s(p + e_y) - s(p - e_y), s(p + e_z) - s(p - e_z)}.
// With kCornerMax it also returns the largest value of the 8 corners, from the same loads.
template <bool kCornerMax = false>
[[gnu::always_inline]] inline int trilinear4(const VoxelRecord* c, ptrdiff_t sy, ptrdiff_t sz,
                                             float fx, float fy, float fz, float out[4]) {
#if defined(__SSE4_1__)
  // Each load takes the two x-neighbours of one cell edge (2 records of 4 int16).
  const auto load = [](const VoxelRecord* e) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(e));
  };
  const auto edge = [fx](__m128i both) {
    const __m128 a = _mm_cvtepi32_ps(_mm_cvtepi16_epi32(both));
    const __m128 b = _mm_cvtepi32_ps(_mm_cvtepi16_epi32(_mm_srli_si128(both, 8)));
    return _mm_add_ps(a, _mm_mul_ps(_mm_set1_ps(fx), _mm_sub_ps(b, a)));
  };
  const auto mix = [](__m128 a, __m128 b, float t) {
    return _mm_add_ps(a, _mm_mul_ps(_mm_set1_ps(t), _mm_sub_ps(b, a)));
  };
  const __m128i e00 = load(c), e10 = load(c + sy), e01 = load(c + sz), e11 = load(c + sz + sy);
  const __m128 c0 = mix(edge(e00), edge(e10), fy);
  const __m128 c1 = mix(edge(e01), edge(e11), fy);
  _mm_storeu_ps(out, mix(c0, c1, fz));
  if constexpr (kCornerMax) {
    // The values are 16-bit lanes 0 and 4 of each edge.
    const __m128i m = _mm_max_epi16(_mm_max_epi16(e00, e10), _mm_max_epi16(e01, e11));
    return std::max(_mm_extract_epi16(m, 0), _mm_extract_epi16(m, 4));
  }
  return 0;
#else
  const auto lane = [&](auto get) {
    const float c00 = lerp(float(get(c[0])), float(get(c[1])), fx);
    const float c10 = lerp(float(get(c[sy])), float(get(c[sy + 1])), fx);
    const float c01 = lerp(float(get(c[sz])), float(get(c[sz + 1])), fx);
    const float c11 = lerp(float(get(c[sz + sy])), float(get(c[sz + sy + 1])), fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  };
  out[0] = lane([](const VoxelRecord& r) { return r.v; });
  out[1] = lane([](const VoxelRecord& r) { return r.dx; });
  out[2] = lane([](const VoxelRecord& r) { return r.dy; });
  out[3] = lane([](const VoxelRecord& r) { return r.dz; });
  if constexpr (kCornerMax) {
    return std::max({c[0].v, c[1].v, c[sy].v, c[sy + 1].v, c[sz].v, c[sz + 1].v, c[sz + sy].v,
                     c[sz + sy + 1].v});
  }
  return 0;
#endif
}

// The cell gradient (Gradient::kCell) at (fx, fy, fz) in the cell whose lowest corner's record
// is `base`: the corner values' differences along each axis, interpolated across the other two,
// scaled to HU/mm. One ray only: it reads the corners apart from the record lanes.
inline void cell_gradient(const FrameConstants& f, ptrdiff_t base, float fx, float fy, float fz,
                          float* gx, float* gy, float* gz) {
  const VoxelRecord* c = f.vox + base;
  const ptrdiff_t sy = f.grid.sy, sz = f.grid.sz;
  const int v000 = c[0].v, v100 = c[1].v, v010 = c[sy].v, v110 = c[sy + 1].v;
  const int v001 = c[sz].v, v101 = c[sz + 1].v, v011 = c[sz + sy].v, v111 = c[sz + sy + 1].v;
  const float dx00 = float(v100 - v000), dx10 = float(v110 - v010);
  const float dx01 = float(v101 - v001), dx11 = float(v111 - v011);
  *gx = lerp(lerp(dx00, dx10, fy), lerp(dx01, dx11, fy), fz) * f.grad_scale[0];
  const float dy0 = float(v010 - v000), dy1 = float(v110 - v100);
  const float dy2 = float(v011 - v001), dy3 = float(v111 - v101);
  *gy = lerp(lerp(dy0, dy1, fx), lerp(dy2, dy3, fx), fz) * f.grad_scale[1];
  const float c0 = lerp(lerp(float(v000), float(v100), fx), lerp(float(v010), float(v110), fx), fy);
  const float c1 = lerp(lerp(float(v001), float(v101), fx), lerp(float(v011), float(v111), fx), fy);
  *gz = (c1 - c0) * f.grad_scale[2];
}

// Trilinear Ds (mm) around q, for the paper's aggressive leap.
inline float interpolated_ds(const FrameConstants& f, const float q[3]) {
  const int bx = int(q[0]), by = int(q[1]), bz = int(q[2]);
  const uint16_t* c = f.ds + f.grid.at(bx, by, bz);
  const ptrdiff_t sy = f.grid.sy, sz = f.grid.sz;
  const float fx = q[0] - float(bx), fy = q[1] - float(by), fz = q[2] - float(bz);
  const float c00 = lerp(float(c[0]), float(c[1]), fx);
  const float c10 = lerp(float(c[sy]), float(c[sy + 1]), fx);
  const float c01 = lerp(float(c[sz]), float(c[sz + 1]), fx);
  const float c11 = lerp(float(c[sz + sy]), float(c[sz + sy + 1]), fx);
  return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz) * f.ds_unit;
}

// Per axis, 1 / (step |d_a|): steps per cell of travel along a. A zero component is raised to a
// tiny one so that every product below stays finite (no 0 * inf): its axis then never limits.
inline void inv_axis_advance(const FrameConstants& f, const Ray& r, float out[3]) {
  for (int a = 0; a < 3; ++a) out[a] = 1.0f / (f.step * std::max(std::fabs(r.d[a]), 1e-20f));
}

}  // namespace detail

}  // namespace leapcast::software
