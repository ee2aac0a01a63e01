// The lossless walk's one trip (sample, classify, shade, composite, leap decision), written once
// over a lane type: Highway vectors (one ray per lane, packet_walk.cpp and leap_packet.cpp) or
// OneRay, plain scalars (the scalar walker, ray_walker-inl.h). Compiled once per Highway target,
// hence the per-target include guard instead of #pragma once.
//
// Why plain scalars and not Highway's one-lane vectors for the scalar walker: the static target
// of this build (x86-64-v2) is Highway's SSSE3, where a one-lane select is three instructions and
// every float-to-int conversion carries an overflow fix-up; a scalar ray pays for those on every
// trip. The step is the same text either way; only OneRay's operators differ.
#if defined(LEAPCAST_SOFTWARE_WALK_STEP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef LEAPCAST_SOFTWARE_WALK_STEP_INL_H_
#undef LEAPCAST_SOFTWARE_WALK_STEP_INL_H_
#else
#define LEAPCAST_SOFTWARE_WALK_STEP_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "ray_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// One ray as a lane type: the descriptors, and the Highway operations the step uses, on plain
// float, int32_t and bool. A mask is a bool, so "any lane" tests are the scalar walker's branches.
struct OneRay {};
struct OneRayI {};
template <class D>
struct LaneTypes {
  using DF = D;
  using DI = hn::RebindToSigned<D>;
  using VF = hn::Vec<DF>;
  using VI = hn::Vec<DI>;
  using MF = hn::Mask<DF>;
  using MI = hn::Mask<DI>;
  static constexpr bool kOneRay = false;
};
template <>
struct LaneTypes<OneRay> {
  using DF = OneRay;
  using DI = OneRayI;
  using VF = float;
  using VI = int32_t;
  using MF = bool;
  using MI = bool;
  static constexpr bool kOneRay = true;
};

HWY_INLINE float Set(OneRay, float v) {
  return v;
}
HWY_INLINE int32_t Set(OneRayI, int32_t v) {
  return v;
}
HWY_INLINE float Zero(OneRay) {
  return 0.0f;
}
HWY_INLINE int32_t Zero(OneRayI) {
  return 0;
}
HWY_INLINE float Add(float a, float b) {
  return a + b;
}
HWY_INLINE int32_t Add(int32_t a, int32_t b) {
  return a + b;
}
HWY_INLINE float Sub(float a, float b) {
  return a - b;
}
HWY_INLINE int32_t Sub(int32_t a, int32_t b) {
  return a - b;
}
HWY_INLINE float Mul(float a, float b) {
  return a * b;
}
HWY_INLINE int32_t Mul(int32_t a, int32_t b) {
  return a * b;
}
HWY_INLINE float Div(float a, float b) {
  return a / b;
}
HWY_INLINE float Min(float a, float b) {
  return std::min(a, b);
}
HWY_INLINE int32_t Min(int32_t a, int32_t b) {
  return std::min(a, b);
}
HWY_INLINE float Max(float a, float b) {
  return std::max(a, b);
}
HWY_INLINE int32_t Max(int32_t a, int32_t b) {
  return std::max(a, b);
}
HWY_INLINE float Abs(float a) {
  return std::fabs(a);
}
HWY_INLINE float Sqrt(float a) {
  return std::sqrt(a);
}
HWY_INLINE int32_t And(int32_t a, int32_t b) {
  return a & b;
}
HWY_INLINE bool And(bool a, bool b) {
  return a && b;
}
HWY_INLINE bool Or(bool a, bool b) {
  return a || b;
}
HWY_INLINE bool AndNot(bool not_a, bool b) {
  return !not_a && b;
}
HWY_INLINE bool Not(bool a) {
  return !a;
}
HWY_INLINE bool Lt(int32_t a, int32_t b) {
  return a < b;
}
HWY_INLINE bool Gt(int32_t a, int32_t b) {
  return a > b;
}
HWY_INLINE bool Eq(int32_t a, int32_t b) {
  return a == b;
}
HWY_INLINE bool Gt(float a, float b) {
  return a > b;
}
HWY_INLINE bool Ge(float a, float b) {
  return a >= b;
}
HWY_INLINE float IfThenElse(bool m, float a, float b) {
  return m ? a : b;
}
HWY_INLINE int32_t IfThenElse(bool m, int32_t a, int32_t b) {
  return m ? a : b;
}
HWY_INLINE float IfThenElseZero(bool m, float a) {
  return m ? a : 0.0f;
}
HWY_INLINE int32_t IfThenElseZero(bool m, int32_t a) {
  return m ? a : 0;
}
HWY_INLINE float IfThenZeroElse(bool m, float a) {
  return m ? 0.0f : a;
}
HWY_INLINE int32_t IfThenZeroElse(bool m, int32_t a) {
  return m ? 0 : a;
}
template <class D>
HWY_INLINE bool RebindMask(D, bool m) {
  return m;
}
HWY_INLINE bool AllFalse(OneRayI, bool m) {
  return !m;
}
HWY_INLINE float ConvertTo(OneRay, int32_t v) {
  return float(v);
}
HWY_INLINE int32_t ConvertTo(OneRayI, float v) {
  return int32_t(v);
}
template <int kBits>
HWY_INLINE int32_t ShiftLeft(int32_t v) {
  return int32_t(uint32_t(v) << kBits);
}
template <int kBits>
HWY_INLINE int32_t ShiftRight(int32_t v) {
  return v >> kBits;
}
HWY_INLINE int32_t ShiftRightSame(int32_t v, int bits) {
  return v >> bits;
}
HWY_INLINE float BitCast(OneRay, int32_t v) {
  float f;
  std::memcpy(&f, &v, sizeof f);
  return f;
}

// Truncation toward zero of floats known to lie in int32_t's range (a position inside the support
// box, a LUT or specular table index). Highway's ConvertTo also saturates positive overflow to
// INT32_MAX, four more instructions a 16-lane vector on the trip's longest chains; in range the
// integers are the same. Lanes whose result is not used may hold anything.
template <class DI, class VF>
HWY_INLINE auto ConvertInRange(DI di, VF v) {
  if constexpr (std::is_same_v<DI, OneRayI>) {
    return ConvertTo(di, v);
  } else {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
    if constexpr (hn::MaxLanes(DI()) == 16) return hn::Vec<DI>{_mm512_cvttps_epi32(v.raw)};
#endif
    return ConvertTo(di, v);
  }
}

// The 64-bit words at `at` (word indices, or byte offsets if `bytes`), split into their low and
// high 32-bit halves, lane for lane. Two 64-bit gathers, not one of 32-bit lanes: on the machine
// this was tuned on (AMD Zen 4) one 8 x 64-bit gather takes about 2.5 ns and one 16 x 32-bit
// gather about 7 ns.
template <class DI>
HWY_INLINE void Gather64(DI di, const int64_t* base, hn::Vec<DI> at, bool bytes, hn::Vec<DI>* lo,
                         hn::Vec<DI>* hi) {
  const hn::Repartition<int64_t, DI> d64;
  const hn::Half<DI> dh;
  const auto a = hn::PromoteTo(d64, hn::LowerHalf(dh, at));
  const auto b = hn::PromoteTo(d64, hn::UpperHalf(dh, at));
  const auto wa =
      hn::BitCast(di, bytes ? hn::GatherOffset(d64, base, a) : hn::GatherIndex(d64, base, a));
  const auto wb =
      hn::BitCast(di, bytes ? hn::GatherOffset(d64, base, b) : hn::GatherIndex(d64, base, b));
  *lo = hn::ConcatEven(di, wb, wa);
  if (hi) *hi = hn::ConcatOdd(di, wb, wa);
}
HWY_INLINE void Gather64(OneRayI, const int64_t* base, int32_t at, bool bytes, int32_t* lo,
                         int32_t* hi) {
  int64_t w;
  std::memcpy(
      &w,
      bytes ? reinterpret_cast<const char*>(base) + at : reinterpret_cast<const char*>(base + at),
      sizeof w);
  *lo = int32_t(uint64_t(w));
  if (hi) *hi = int32_t(uint64_t(w) >> 32);
}
// The 32-bit words at byte offsets `at`.
template <class DI>
HWY_INLINE hn::Vec<DI> Gather32(DI di, const int32_t* base, hn::Vec<DI> at) {
  return hn::GatherOffset(di, base, at);
}
HWY_INLINE int32_t Gather32(OneRayI, const int32_t* base, int32_t at) {
  int32_t w;
  std::memcpy(&w, reinterpret_cast<const char*>(base) + at, sizeof w);
  return w;
}

// The LUT entries si and si + 1 of 16 lanes as eight vectors, r, g, b, a of entry si then of
// si + 1: one 32-byte load per lane (the two entries are adjacent) and an 8 x 8 transpose in each
// 256-bit half, instead of eight 64-bit gathers. AVX-512 only, as the cell register. The same
// words the gathers would read (lut_alpha and lut_blue hold the LUT's a and b).
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
constexpr bool kLutRows = true;
template <class VI, class VF>
HWY_INLINE void LutRows16(const LutEntry* lut, VI si, VF out[8]) {
  static_assert(sizeof(LutEntry) == 16);
  alignas(64) int32_t at[16];
  // Byte offsets, so that each row's address is the base plus one reloaded index (a scaled index
  // was two more scalar instructions a row).
  _mm512_store_si512(at, _mm512_slli_epi32(si.raw, 4));
  // Read back through memory: GCC would otherwise take the indices out of the vector register by
  // lane extracts, two-uop moves that cost more than a store and 16 reloads.
  asm("" : "+m"(at));
  const char* base = reinterpret_cast<const char*>(lut);
  const auto row = [&](int l) {
    return _mm256_loadu_ps(reinterpret_cast<const float*>(base + at[l]));
  };
  __m512 v[8];
  for (int j = 0; j < 8; ++j) {
    v[j] = _mm512_insertf32x8(_mm512_castps256_ps512(row(j)), row(j + 8), 1);
  }
  __m512 t[8], u[8];
  for (int j = 0; j < 4; ++j) {
    t[2 * j] = _mm512_unpacklo_ps(v[2 * j], v[2 * j + 1]);
    t[2 * j + 1] = _mm512_unpackhi_ps(v[2 * j], v[2 * j + 1]);
  }
  for (int j = 0; j < 2; ++j) {
    u[4 * j] = _mm512_shuffle_ps(t[4 * j], t[4 * j + 2], 0x44);
    u[4 * j + 1] = _mm512_shuffle_ps(t[4 * j], t[4 * j + 2], 0xEE);
    u[4 * j + 2] = _mm512_shuffle_ps(t[4 * j + 1], t[4 * j + 3], 0x44);
    u[4 * j + 3] = _mm512_shuffle_ps(t[4 * j + 1], t[4 * j + 3], 0xEE);
  }
  // 128-bit blocks: entry si's fields from blocks 0 and 2, entry si + 1's from 1 and 3.
  const __m512i first = _mm512_set_epi32(27, 26, 25, 24, 11, 10, 9, 8, 19, 18, 17, 16, 3, 2, 1, 0);
  const __m512i second =
      _mm512_set_epi32(31, 30, 29, 28, 15, 14, 13, 12, 23, 22, 21, 20, 7, 6, 5, 4);
  for (int k = 0; k < 4; ++k) {
    out[k].raw = _mm512_permutex2var_ps(u[k], first, u[k + 4]);
    out[k + 4].raw = _mm512_permutex2var_ps(u[k], second, u[k + 4]);
  }
}
// Gather64 with byte offsets for 16 lanes, as one 64-bit load per lane: for a small table whose
// address waits on a long chain (the specular table after the shading's square root and
// division), where a gather's latency would sit on it.
template <class DI>
HWY_INLINE void Words64Of16(DI di, const void* base, hn::Vec<DI> at, hn::Vec<DI>* lo,
                            hn::Vec<DI>* hi) {
  alignas(64) int32_t off[16];
  _mm512_store_si512(off, at.raw);
  asm("" : "+m"(off));
  const char* b = static_cast<const char*>(base);
  const auto word = [&](int l) {
    int64_t w;
    std::memcpy(&w, b + off[l], sizeof w);
    return w;
  };
  __m128i p[8];
  for (int k = 0; k < 8; ++k) p[k] = _mm_set_epi64x(word(2 * k + 1), word(2 * k));
  __m256i q[4];
  for (int k = 0; k < 4; ++k) {
    q[k] = _mm256_inserti128_si256(_mm256_castsi128_si256(p[2 * k]), p[2 * k + 1], 1);
  }
  const hn::Vec<DI> wa{_mm512_inserti64x4(_mm512_castsi256_si512(q[0]), q[1], 1)};
  const hn::Vec<DI> wb{_mm512_inserti64x4(_mm512_castsi256_si512(q[2]), q[3], 1)};
  *lo = hn::ConcatEven(di, wb, wa);
  *hi = hn::ConcatOdd(di, wb, wa);
}
// The 32-bit words at byte offsets `at` of 16 lanes, one load per lane: Gather64's low halves
// (the cell distance's byte), for the leap decision's chain.
template <class DI>
HWY_INLINE hn::Vec<DI> Words32Of16(DI, const void* base, hn::Vec<DI> at) {
  alignas(64) int32_t off[16];
  _mm512_store_si512(off, at.raw);
  asm("" : "+m"(off));
  const char* b = static_cast<const char*>(base);
  const auto word = [&](int l) {
    int32_t w;
    std::memcpy(&w, b + off[l], sizeof w);
    return w;
  };
  __m128i p[4];
  for (int k = 0; k < 4; ++k) {
    p[k] = _mm_set_epi32(word(4 * k + 3), word(4 * k + 2), word(4 * k + 1), word(4 * k));
  }
  const __m256i q0 = _mm256_inserti128_si256(_mm256_castsi128_si256(p[0]), p[1], 1);
  const __m256i q1 = _mm256_inserti128_si256(_mm256_castsi128_si256(p[2]), p[3], 1);
  return hn::Vec<DI>{_mm512_inserti64x4(_mm512_castsi256_si512(q0), q1, 1)};
}
#else
constexpr bool kLutRows = false;
template <class DI, class VI>
HWY_INLINE VI Words32Of16(DI, const void*, VI at) {
  return at;
}
template <class VI, class VF>
HWY_INLINE void LutRows16(const LutEntry*, VI, VF*) {}
template <class DI, class VI>
HWY_INLINE void Words64Of16(DI, const void*, VI, VI*, VI*) {}
#endif
// Whether lane type DF reads its small tables by per-lane loads (the helpers above).
template <class DF>
constexpr bool PerLaneLoads() {
  if constexpr (LaneTypes<DF>::kOneRay) {
    return false;
  } else {
    return kLutRows && hn::MaxLanes(DF()) == 16;
  }
}

// GridAddress::at, lane for lane (coordinates >= 0).
template <class DI, class VI>
HWY_INLINE VI GridAt(DI di, const GridAddress& g, VI x, VI y, VI z) {
  const VI mask = Set(di, g.mask);
  const VI brick = Add(Add(Mul(ShiftRightSame(z, g.shift), Set(di, g.bricks_xy)),
                           Mul(ShiftRightSame(y, g.shift), Set(di, g.bricks_x))),
                       ShiftRightSame(x, g.shift));
  const VI local =
      Add(Add(Mul(And(z, mask), Set(di, g.sz)), Mul(And(y, mask), Set(di, g.sy))), And(x, mask));
  return Add(Mul(brick, Set(di, g.brick_size)), local);
}

// The leap decision at positions q in cells b, whose storage index (GridAt) is `cell` (lanes in
// `live`; every other lane's `cell` must still be a valid index, such as 0): the cell distance c
// and the leap length k in steps (k >= 2 leaps; below that the trip takes one sample). Along
// each axis the ray may travel to the far face of its own cell (room, exact: q and the face are
// within a factor 2 of each other) plus c - 1 more cells, all of them transparent; where c
// saturates, Ds at the voxel nearest the sample may reach further. `up` marks the axes the ray
// travels up, `inv` is detail::inv_axis_advance. Counts the Ds leaps into *ds_leaps.
template <class DF>
struct LeapTrip {
  using T = LaneTypes<DF>;
  using VF = typename T::VF;
  using VI = typename T::VI;
  using MI = typename T::MI;
  using MF = typename T::MF;

  VI c, k;

  HWY_INLINE LeapTrip(DF df, const FrameConstants& f, MI live, const VF q[3], const VI b[3],
                      VI cell, const MF up[3], const VF inv[3], VI* ds_leaps) {
    const typename T::DI di;
    const VI one = Set(di, 1);
    // The byte grid is read a 64-bit word at a byte offset and masked: every padded grid has 8
    // elements of slack past its last one (PaddedLayout::size), so the word stays inside it.
    if constexpr (PerLaneLoads<DF>()) {
      c = Words32Of16(di, f.cell_dist, cell);
    } else {
      Gather64(di, reinterpret_cast<const int64_t*>(f.cell_dist), cell, true, &c, nullptr);
    }
    c = And(c, Set(di, 0xFF));
    const VF base = Sub(ConvertTo(df, Sub(c, one)), Set(df, f.cell_slack));
    VF x[3];
    for (int a = 0; a < 3; ++a) {
      const VF room = IfThenElse(up[a], Sub(ConvertTo(df, Add(b[a], one)), q[a]),
                                 Sub(q[a], ConvertTo(df, b[a])));
      x[a] = Mul(Add(room, base), inv[a]);
    }
    const VF xm = Min(Min(x[0], x[1]), x[2]);
    k = IfThenElseZero(RebindMask(di, Ge(xm, Set(df, 1.0f))), Add(ConvertInRange(di, xm), one));
    // (xm is bounded by the axis the ray advances most along. Were it past INT32_MAX, ConvertTo's
    // saturation and the plain truncation would both make k negative: no leap, and no Ds leap
    // either, whose steps are positive.)
    const MI at_cap = And(live, Eq(c, Set(di, kCellDistanceCap)));
    if (!AllFalse(di, at_cap)) [[unlikely]] {
      // Deep in empty space the cell distance saturates and Ds may reach further. Integer from
      // here on: Ds is stored in 1/kDsUnitsPerStep steps, rounded down, and the margin rounded
      // up, so k * step <= Ds - margin holds exactly. q > 0, so truncating q + 0.5 rounds.
      const VF half = Set(df, 0.5f);
      const VI near = IfThenElseZero(
          at_cap, GridAt(di, f.grid, ConvertTo(di, Add(q[0], half)), ConvertTo(di, Add(q[1], half)),
                         ConvertTo(di, Add(q[2], half))));
      const VI room = Sub(And(Gather32(di, reinterpret_cast<const int32_t*>(f.ds), Add(near, near)),
                              Set(di, 0xFFFF)),
                          Set(di, f.margin_units));
      const VI steps = ShiftRight<kDsUnitsPerStepLog2>(room);
      const MI use = And(And(at_cap, Gt(room, Set(di, kDsUnitsPerStep - 1))), Gt(steps, k));
      k = IfThenElse(use, steps, k);
      *ds_leaps = Add(*ds_leaps, IfThenElseZero(use, one));
    }
  }
};

// The cell register, as the hardware's: each lane's last cell and its 8 corner records, so that
// a sample in the cell of the lane's previous read reads nothing. Only the lanes whose cell
// changed are read, one lane at a time by masked one-word broadcasts (all 16 at once by
// gathers). AVX-512 only: it needs one-lane masks on 64-bit lanes, and on the machine it was
// tuned on (AMD Zen 4) a masked gather costs a full one whatever its mask, so a gather of the
// changed lanes only would save nothing. A record is a function of its cell within a frame, so a
// reused word is the word a gather would return: the arithmetic after it, and so every pixel and
// count, is unchanged.
struct CellRegister {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  static constexpr bool kOn = true;
  __m512i cell;         // 32-bit lanes: the cell each lane's words hold, -1 for none
  __m512i words[8][2];  // per corner, the records of lanes 0-7 and 8-15

  HWY_INLINE void reset() {
    cell = _mm512_set1_epi32(-1);
    for (auto& w : words) w[0] = w[1] = _mm512_setzero_si512();
  }
  // Reads the corners of the lanes in `need` whose cell is not held; returns the gathers' vector
  // count (0, 1 or 2, eight corners each).
  HWY_INLINE int refresh(const int64_t* records, const int32_t* corner, __m512i at,
                         __mmask16 need) {
    const __mmask16 changed = _mm512_mask_cmpneq_epi32_mask(need, at, cell);
    if (changed == 0) return 0;
    // Two more steps of the same kind ahead, at + 2 (at - last), prefetched below: a ray that
    // crossed a face of one axis is likely to cross that axis again, and a reload that misses
    // the cache sits on the trip's chain (`ramp 50 +150`'s walk 11 % less CPU with it). Nothing
    // prefetched is read here, so no word, pixel or count changes.
    const __m512i ahead = _mm512_sub_epi32(_mm512_add_epi32(at, _mm512_add_epi32(at, at)),
                                           _mm512_add_epi32(cell, cell));
    cell = _mm512_mask_mov_epi32(cell, changed, at);
    if (changed == 0xFFFF) {
      const __m512i a0 = _mm512_cvtepi32_epi64(_mm512_castsi512_si256(at));
      const __m512i a1 = _mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(at, 1));
      for (int c = 0; c < 8; ++c) {
        words[c][0] = _mm512_i64gather_epi64(a0, records + corner[c], 8);
        words[c][1] = _mm512_i64gather_epi64(a1, records + corner[c], 8);
      }
      return 2;
    }
    // The changed lanes one at a time, each corner's record broadcast into its lane from memory
    // under a one-lane mask: the records of a cell's x edge are adjacent words in L1 at the wall,
    // and eight one-word loads per lane cost less than a gather's eight lanes of address work.
    // The same words a gather would return; the count is the gathers' vector count as before
    // (one vector of up to eight cells), the roofline's measure of the register's reloads.
    // On this machine a masked gather of a half's changed lanes was slower even with 5 of its 8
    // lanes changed (docs/performance.md). The changed lanes' cells are packed in lane order (a
    // register compress: Zen 4's compressing store is microcoded), so that the loop below walks
    // them with one running index, each lane's one-lane mask the lowest bit left: 17
    // instructions a changed lane where the lane number's extraction and seven address sums
    // made 22 (26 with the prefetch, which pays at the deep translucent frames).
    alignas(64) int32_t cells[16], aheads[16];
    _mm512_store_si512(cells, _mm512_maskz_compress_epi32(changed, at));
    _mm512_store_si512(aheads, _mm512_maskz_compress_epi32(changed, ahead));
    // Corner c + 1 is the word after corner c: the x edges' first words, so that a corner's
    // address is one of four base registers plus the cell (and 8 bytes).
    const int64_t *const e0 = records + corner[0], *const e1 = records + corner[2];
    const int64_t *const e2 = records + corner[4], *const e3 = records + corner[6];
    int j = 0;
    for (int h = 0; h < 2; ++h) {
      const uint32_t half = (changed >> (8 * h)) & 0xFF;
      if (half == 0) continue;
      __m512i w[8];
      for (int c = 0; c < 8; ++c) w[c] = words[c][h];
      for (uint32_t m = half; m != 0; m &= m - 1, ++j) {
        const int64_t at_cell = cells[j];
        const __mmask8 k = __mmask8(m & (0u - m));
        w[0] = _mm512_mask_set1_epi64(w[0], k, e0[at_cell]);
        w[1] = _mm512_mask_set1_epi64(w[1], k, e0[at_cell + 1]);
        w[2] = _mm512_mask_set1_epi64(w[2], k, e1[at_cell]);
        w[3] = _mm512_mask_set1_epi64(w[3], k, e1[at_cell + 1]);
        w[4] = _mm512_mask_set1_epi64(w[4], k, e2[at_cell]);
        w[5] = _mm512_mask_set1_epi64(w[5], k, e2[at_cell + 1]);
        w[6] = _mm512_mask_set1_epi64(w[6], k, e3[at_cell]);
        w[7] = _mm512_mask_set1_epi64(w[7], k, e3[at_cell + 1]);
        // As an integer: the guess may lie outside the grid (after a leap, or a lane's first
        // cell), where a pointer could not point; a prefetch of any address is harmless.
        const uintptr_t next = uintptr_t(int64_t(aheads[j]) * int64_t(sizeof *e0));
        // (By asm: GCC dropped _mm_prefetch of an address made from an integer.)
        const auto ahead_of = [&](const int64_t* e) {
          asm volatile("prefetcht0 (%0)" : : "r"(reinterpret_cast<uintptr_t>(e) + next));
        };
        ahead_of(e0);
        ahead_of(e1);
        ahead_of(e2);
        ahead_of(e3);
      }
      for (int c = 0; c < 8; ++c) words[c][h] = w[c];
    }
    return __builtin_popcount(changed) <= 8 ? 1 : 2;
  }
#else
  static constexpr bool kOn = false;
  HWY_INLINE void reset() {}
#endif
};
// One ray needs none: trilinear4 reads its cell in four loads.
struct NoCellRegister {
  static constexpr bool kOn = false;
  HWY_INLINE void reset() {}
};

// The eight corners of each lane's cell, their maximum (exactly the cell maximum) and the
// trilinear value and record differences at the lane's position. Many lanes: 64-bit gathers, one
// record per corner and lane (through the cell register where there is one), the edges along x
// interpolated at once. One ray: trilinear4, a 16-byte load per cell edge across the record's
// four fields. The same IEEE operations in the same order (x, then y, then z) either way.
template <class DF, Shading S>
struct Corners {
  using T = LaneTypes<DF>;
  using VF = typename T::VF;
  using VI = typename T::VI;
  using MI = typename T::MI;

  VF e_v[4], e_x[4], e_y[4], e_z[4];  // edges along x, in trilinear4's order
  VI vmax;
  VF fy, fz;

  // The corners of the lanes in `need` (the others' are left unspecified); returns the corner
  // gathers' vector count (eight corners each).
  // (R is CellRegister; a template so that its AVX-512 members are only named where they exist.)
  template <class R>
  HWY_INLINE int read(const FrameConstants& f, VI base, VF fx, MI need, R& reg) {
    const DF df;
    const typename T::DI di;
    const auto* records = reinterpret_cast<const int64_t*>(f.vox);  // one record per word
    const int32_t sy = f.grid.sy, sz = f.grid.sz;
    const int32_t corner[8] = {0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1};
    const auto lerp = [](VF a, VF b, VF t) { return Add(a, Mul(t, Sub(b, a))); };
    const auto low16 = [&](VI w) { return ConvertTo(df, ShiftRight<16>(ShiftLeft<16>(w))); };
    const auto high16 = [&](VI w) { return ConvertTo(df, ShiftRight<16>(w)); };
    int vectors = 2;
    constexpr bool kRegister = R::kOn && hn::MaxLanes(DF()) == 16;
    if constexpr (kRegister) vectors = reg.refresh(records, corner, base.raw, need.raw);
    (void)need;
    (void)reg;
    vmax = Zero(di);
    for (int e = 0; e < 4; ++e) {
      VI a_lo, a_hi, b_lo, b_hi;
      if constexpr (kRegister) {
        const auto split = [&](const auto* w, VI* lo, VI* hi) {
          const VI wa{w[0]}, wb{w[1]};
          *lo = hn::ConcatEven(di, wb, wa);
          *hi = hn::ConcatOdd(di, wb, wa);
        };
        split(reg.words[2 * e], &a_lo, &a_hi);
        split(reg.words[2 * e + 1], &b_lo, &b_hi);
      } else {
        Gather64(di, records + corner[2 * e], base, false, &a_lo, &a_hi);
        Gather64(di, records + corner[2 * e + 1], base, false, &b_lo, &b_hi);
      }
      const VI va = ShiftRight<16>(ShiftLeft<16>(a_lo));
      const VI vb = ShiftRight<16>(ShiftLeft<16>(b_lo));
      vmax = Max(vmax, Max(va, vb));
      e_v[e] = lerp(ConvertTo(df, va), ConvertTo(df, vb), fx);
      e_x[e] = lerp(high16(a_lo), high16(b_lo), fx);
      if constexpr (S != Shading::kNone) {
        e_y[e] = lerp(low16(a_hi), low16(b_hi), fx);
        e_z[e] = lerp(high16(a_hi), high16(b_hi), fx);
      }
    }
    return vectors;
  }
  HWY_INLINE VF across(const VF* e) const {
    const auto lerp = [](VF a, VF b, VF t) { return Add(a, Mul(t, Sub(b, a))); };
    return lerp(lerp(e[0], e[1], fy), lerp(e[2], e[3], fy), fz);
  }
  HWY_INLINE VF value() const { return across(e_v); }
  HWY_INLINE void differences(VF* gx, VF* gy, VF* gz) const {
    *gx = across(e_x);
    *gy = across(e_y);
    *gz = across(e_z);
  }
};
template <Shading S>
struct Corners<OneRay, S> {
  float lanes[4];
  int32_t vmax;
  float fy, fz;

  [[gnu::always_inline]] inline int read(const FrameConstants& f, int32_t base, float fx, bool,
                                         NoCellRegister&) {
    vmax = detail::trilinear4<true>(f.vox + base, f.grid.sy, f.grid.sz, fx, fy, fz, lanes);
    return 0;
  }
  float value() const { return lanes[0]; }
  void differences(float* gx, float* gy, float* gz) const {
    *gx = lanes[1];
    *gy = lanes[2];
    *gz = lanes[3];
  }
};

// What a trip did, across its lanes (many lanes only: they price a frame in gathers).
struct TripCounts {
  uint64_t trips = 0, open = 0, dense = 0, shade = 0;
  uint64_t corner_vectors = 0;  // corner gathers issued, in vectors of eight corners
};

// The rays in flight, one per lane, and the trip that moves each by one iteration. A trip is
// RayWalker's step (ray_walker-inl.h) for one ray and packet_walk's loop body for many.
template <class DF>
struct WalkLanes {
  using T = LaneTypes<DF>;
  using DI = typename T::DI;
  using VF = typename T::VF;
  using VI = typename T::VI;
  using MF = typename T::MF;
  using MI = typename T::MI;

  VF ex, ey, ez;      // the eye, padded index space
  VF dx, dy, dz;      // direction in index units per mm
  VF wx, wy, wz;      // unit world direction, for shading
  VF inv[3];          // detail::inv_axis_advance
  MF up[3];           // the axes the ray travels up
  VI i, end;          // the next sample index and i1 + 1
  VF t_paper, t_end;  // the paper's leap only: the position along the ray, mm, and its last
  VF acc_r, acc_g, acc_b, acc_a, hit_t;
  VI first, samples, shaded, leaps, ds_leaps, skipped;
  MI live;  // lanes with a ray and iterations left
  // Many lanes: the cell register, reset() before the first trip.
  std::conditional_t<T::kOneRay, NoCellRegister, CellRegister> reg;

  // One trip of every live lane. Returns the live lanes whose ray ended in it (it stopped, or
  // passed its last index); `live` is left to the caller. kPlain: the paper's plain Pure, every
  // sample classified with no cell test first.
  template <Shading S, Gradient G, LeapMode M, bool kPlain>
  HWY_INLINE MI trip(const FrameConstants& f, bool ert, TripCounts& n) {
    static_assert(!kPlain || M == LeapMode::kPure, "plain sampling is a pure-mode variant");
    static_assert(T::kOneRay || (G != Gradient::kCell && M != LeapMode::kPaper && !kPlain),
                  "the cell gradient, the paper's leap and plain sampling take one ray");
    const DF df;
    const DI di;
    const VI zero = Zero(di), one = Set(di, 1);
    const VF step = Set(df, f.step);
    const VI transparent_max = Set(di, f.transparent_max);
    const MI none = Lt(zero, zero);
    ++n.trips;
    VF t;
    if constexpr (M == LeapMode::kPaper) {
      t = t_paper;
    } else {
      t = Mul(ConvertTo(df, i), step);
    }
    const VF q[3] = {Add(ex, Mul(t, dx)), Add(ey, Mul(t, dy)), Add(ez, Mul(t, dz))};
    // q > 0 inside the support box, so truncation is floor. Empty lanes read cell 0.
    const VI b[3] = {ConvertInRange(di, q[0]), ConvertInRange(di, q[1]), ConvertInRange(di, q[2])};
    const VI cell = IfThenElseZero(live, GridAt(di, f.grid, b[0], b[1], b[2]));
    const VF fx = Sub(q[0], ConvertTo(df, b[0]));
    Corners<DF, S> corners;
    corners.fy = Sub(q[1], ConvertTo(df, b[1]));
    corners.fz = Sub(q[2], ConvertTo(df, b[2]));
    // stay: the lanes that take a sample position (counted as a sample); visible: of those, the
    // ones whose cell maximum is above the transparent prefix (cell distance 0 is exactly that).
    MI leap = none, stay = live, visible;
    VI k = zero;
    VF ds = Zero(df);
    bool have_corners = false;
    const auto cell_max = [&](MI m) {
      VI cmax;
      if constexpr (PerLaneLoads<DF>()) {
        cmax = Words32Of16(di, f.cell_max, Add(cell, cell));
      } else {
        Gather64(di, reinterpret_cast<const int64_t*>(f.cell_max), Add(cell, cell), true, &cmax,
                 nullptr);
      }
      return And(m, Gt(And(cmax, Set(di, 0xFFFF)), transparent_max));
    };
    if constexpr (M == LeapMode::kLossless && !T::kOneRay) {
      // Many lanes: the corners first, in every live lane. Most trips at the wall have some lane
      // in a visible cell, so they skip the cell distance's gathers and the leap length.
      n.corner_vectors += corners.read(f, cell, fx, live, reg);
      have_corners = true;
      visible = And(live, Gt(corners.vmax, transparent_max));
      const MI open = AndNot(visible, live);
      if (!AllFalse(di, open)) {
        ++n.open;
        const LeapTrip<DF> lt(df, f, open, q, b, cell, up, inv, &ds_leaps);
        k = lt.k;
        leap = And(open, Gt(k, one));
      }
      stay = AndNot(leap, live);
    } else if constexpr (M == LeapMode::kLossless) {
      // One ray: the cell distance first, so that a leap reads no corner. A trip that does not
      // leap samples this cell: its record loads start now, to overlap the distance's miss.
      __builtin_prefetch(f.cell_max + cell);
      __builtin_prefetch(f.vox + cell);
      const LeapTrip<DF> lt(df, f, live, q, b, cell, up, inv, &ds_leaps);
      k = lt.k;
      leap = And(live, Gt(k, one));
      stay = AndNot(leap, live);
      // The cell distance may be a lower bound (0 for a transparent cell): the cell test decides.
      visible = And(stay, Not(Gt(lt.c, zero)));
      if (!AllFalse(di, visible)) visible = cell_max(visible);
    } else if constexpr (M == LeapMode::kPaper) {
      // The interpolated Ds, off the sample grid.
      ds = Set(df, detail::interpolated_ds(f, q));
      leap = And(live, RebindMask(di, Ge(ds, step)));
      stay = AndNot(leap, live);
      visible = cell_max(stay);
    } else if constexpr (kPlain) {
      // The corner maximum still clamps the value exactly as the cell test's path does.
      corners.read(f, cell, fx, live, reg);
      have_corners = true;
      visible = And(live, Gt(corners.vmax, transparent_max));
    } else {
      visible = cell_max(live);
    }
    if constexpr (M == LeapMode::kLossless) {
      leaps = Add(leaps, IfThenElseZero(leap, one));
      skipped = Add(skipped, IfThenElseZero(leap, Min(k, Sub(end, i))));
    } else if constexpr (M == LeapMode::kPaper) {
      leaps = Add(leaps, IfThenElseZero(leap, one));
    }
    samples = Add(samples, IfThenElseZero(stay, one));
    const MI classify = kPlain ? live : visible;
    MI stop = none;
    if (!AllFalse(di, classify)) {
      ++n.dense;
      first = IfThenElse(And(visible, Lt(first, zero)), i, first);
      if (!have_corners) {
        n.corner_vectors += corners.read(f, IfThenElseZero(classify, cell), fx, classify, reg);
      }
      stop = sample<S, G>(f, corners, classify, t, cell, fx, ert, n);
    }
    if constexpr (M == LeapMode::kPaper) {
      t_paper = IfThenElse(RebindMask(df, leap), Add(t_paper, ds),
                           IfThenElse(RebindMask(df, stay), Add(t_paper, step), t_paper));
      i = Add(i, IfThenElseZero(stay, one));
      return And(live, Or(stop, RebindMask(di, Gt(t_paper, t_end))));
    } else {
      i = Add(i, IfThenElse(leap, k, IfThenElseZero(stay, one)));
      return And(live, Or(stop, Not(Lt(i, end))));
    }
  }

  // Classifies, shades and composites the lanes in `classify` at t; returns the lanes whose
  // opacity reached the ERT threshold (with ert). Every table is read with 64-bit words: an {r, g}
  // LUT pair, or two adjacent entries of the alpha, blue or specular table; on AVX-512 by
  // per-lane loads instead (LutRows16, Words64Of16).
  template <Shading S, Gradient G>
  HWY_INLINE MI sample(const FrameConstants& f, const Corners<DF, S>& corners, MI classify, VF t,
                       VI cell, VF fx, bool ert, TripCounts& n) {
    const DF df;
    const DI di;
    const VI zero = Zero(di), one = Set(di, 1);
    const VF zero_f = Zero(df), one_f = Set(df, 1.0f);
    const auto lerp = [](VF a, VF b, VF x) { return Add(a, Mul(x, Sub(b, a))); };
    MI stop = Lt(zero, zero);
    const VF s = Min(Max(corners.value(), zero_f), ConvertTo(df, corners.vmax));
    const VI si = IfThenElseZero(classify, ConvertInRange(di, s));
    const VF sf = Sub(s, ConvertTo(df, si));
    const VI si4 = ShiftLeft<2>(si);
    VF alpha;
    constexpr bool kRows = PerLaneLoads<DF>();
    [[maybe_unused]] VF rows[8];  // with kRows: r, g, b, a of entry si, then of si + 1
    if constexpr (T::kOneRay) {
      // One ray reads the LUT's two entries whole (they hold the channel tables' values).
      alpha = lerp(f.lut[si].a, f.lut[si + 1].a, sf);
    } else if constexpr (kRows) {
      LutRows16(f.lut, si, rows);
      alpha = lerp(rows[3], rows[7], sf);
    } else {
      VI aa, ab;  // alpha of entries si and si + 1
      Gather64(di, reinterpret_cast<const int64_t*>(f.lut_alpha), si4, true, &aa, &ab);
      alpha = lerp(BitCast(df, aa), BitCast(df, ab), sf);
    }
    const MI shade = And(classify, RebindMask(di, Gt(alpha, zero_f)));
    if (AllFalse(di, shade)) return stop;
    ++n.shade;
    const MI first_hit = And(shade, Eq(shaded, zero));
    hit_t = IfThenElse(RebindMask(df, first_hit), t, hit_t);
    shaded = Add(shaded, IfThenElseZero(shade, one));
    VF r, g, b;
    if constexpr (T::kOneRay) {
      const LutEntry& la = f.lut[si];
      const LutEntry& lb = f.lut[si + 1];
      r = lerp(la.r, lb.r, sf);
      g = lerp(la.g, lb.g, sf);
      b = lerp(la.b, lb.b, sf);
    } else if constexpr (kRows) {
      r = lerp(rows[0], rows[4], sf);
      g = lerp(rows[1], rows[5], sf);
      b = lerp(rows[2], rows[6], sf);
    } else {
      const auto* lut = reinterpret_cast<const int64_t*>(f.lut);  // {r, g}, {b, a} per entry
      const VI la = Add(si, si);  // LUT word index of entry si's {r, g}
      VI r_a, g_a, r_b, g_b, ba, bb;
      Gather64(di, lut, la, false, &r_a, &g_a);
      Gather64(di, lut, Add(la, Set(di, 2)), false, &r_b, &g_b);
      Gather64(di, reinterpret_cast<const int64_t*>(f.lut_blue), si4, true, &ba, &bb);
      r = lerp(BitCast(df, r_a), BitCast(df, r_b), sf);
      g = lerp(BitCast(df, g_a), BitCast(df, g_b), sf);
      b = lerp(BitCast(df, ba), BitCast(df, bb), sf);
    }
    if constexpr (S != Shading::kNone) {
      VF gx, gy, gz;
      if constexpr (G == Gradient::kCell) {
        detail::cell_gradient(f, cell, fx, corners.fy, corners.fz, &gx, &gy, &gz);
      } else {
        corners.differences(&gx, &gy, &gz);
        gx = Mul(gx, Set(df, f.grad_scale[0]));
        gy = Mul(gy, Set(df, f.grad_scale[1]));
        gz = Mul(gz, Set(df, f.grad_scale[2]));
      }
      const VF g2 = Add(Add(Mul(gx, gx), Mul(gy, gy)), Mul(gz, gz));
      const VF dot = Add(Add(Mul(gx, wx), Mul(gy, wy)), Mul(gz, wz));
      // A flat neighbourhood is lit as if it faced the light.
      const VF cosine = IfThenElse(Gt(g2, zero_f), Min(Div(Abs(dot), Sqrt(g2)), one_f), one_f);
      const VF light = Add(Set(df, f.ka), Mul(Set(df, f.kd), cosine));
      r = Mul(r, light);
      g = Mul(g, light);
      b = Mul(b, light);
      if constexpr (S == Shading::kPhong) {
        // ks * c^shininess from a fine table: pow per sample would cost more than the rest.
        const VF xs = Mul(cosine, Set(df, float(kSpecularTable)));
        const VI j =
            IfThenElseZero(shade, Min(ConvertInRange(di, xs), Set(di, kSpecularTable - 1)));
        VI s0, s1;  // entries j and j + 1
        if constexpr (kRows) {
          Words64Of16(di, f.specular, ShiftLeft<2>(j), &s0, &s1);
        } else {
          Gather64(di, reinterpret_cast<const int64_t*>(f.specular), ShiftLeft<2>(j), true, &s0,
                   &s1);
        }
        const VF spec = lerp(BitCast(df, s0), BitCast(df, s1), Sub(xs, ConvertTo(df, j)));
        r = Add(r, spec);
        g = Add(g, spec);
        b = Add(b, spec);
      }
      r = Min(r, one_f);
      g = Min(g, one_f);
      b = Min(b, one_f);
    }
    const MF shade_f = RebindMask(df, shade);
    const VF w = Mul(Sub(one_f, acc_a), alpha);
    acc_r = IfThenElse(shade_f, Add(acc_r, Mul(w, r)), acc_r);
    acc_g = IfThenElse(shade_f, Add(acc_g, Mul(w, g)), acc_g);
    acc_b = IfThenElse(shade_f, Add(acc_b, Mul(w, b)), acc_b);
    acc_a = IfThenElse(shade_f, Add(acc_a, w), acc_a);
    if (ert) stop = And(shade, RebindMask(di, Ge(acc_a, Set(df, f.ert))));
    return stop;
  }
};

}  // namespace leapcast::software::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // LEAPCAST_SOFTWARE_WALK_STEP_INL_H_
