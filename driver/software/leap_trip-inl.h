// One lossless leap trip in SIMD lanes, shared by leap_packet.cpp and packet_walk.cpp: compiled
// once per Highway target, hence the per-target include guard instead of #pragma once.
#if defined(LEAPCAST_SOFTWARE_LEAP_TRIP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef LEAPCAST_SOFTWARE_LEAP_TRIP_INL_H_
#undef LEAPCAST_SOFTWARE_LEAP_TRIP_INL_H_
#else
#define LEAPCAST_SOFTWARE_LEAP_TRIP_INL_H_
#endif

#include <hwy/highway.h>

#include "ray_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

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

// GridAddress::at, lane for lane (coordinates >= 0).
template <class DI>
HWY_INLINE hn::Vec<DI> GridAt(DI di, const GridAddress& g, hn::Vec<DI> x, hn::Vec<DI> y,
                              hn::Vec<DI> z) {
  const auto mask = hn::Set(di, g.mask);
  const auto brick =
      hn::Add(hn::Add(hn::Mul(hn::ShiftRightSame(z, g.shift), hn::Set(di, g.bricks_xy)),
                      hn::Mul(hn::ShiftRightSame(y, g.shift), hn::Set(di, g.bricks_x))),
              hn::ShiftRightSame(x, g.shift));
  const auto local = hn::Add(hn::Add(hn::Mul(hn::And(z, mask), hn::Set(di, g.sz)),
                                     hn::Mul(hn::And(y, mask), hn::Set(di, g.sy))),
                             hn::And(x, mask));
  return hn::Add(hn::Mul(brick, hn::Set(di, g.brick_size)), local);
}

// A trip of RayWalker<..., LeapMode::kLossless, ...>::step at positions q in cells b, whose
// storage index (GridAt) is `cell` (lanes in `live`; every other lane's `cell` must still be a
// valid index, such as 0): the cell distance c and the leap length k in steps (k >= 2
// leaps; below that the trip takes one sample), the cell-distance rule of detail::cell_leap
// raised by Ds where c saturates, operation for operation. `up` marks the axes the ray travels
// up, `inv` is detail::inv_axis_advance. Counts the Ds leaps into *ds_leaps.
template <class DF>
struct LeapTrip {
  using DI = hn::RebindToSigned<DF>;
  using VF = hn::Vec<DF>;
  using VI = hn::Vec<DI>;
  using MI = hn::Mask<DI>;
  using MF = hn::Mask<DF>;

  VI c, k;

  LeapTrip(DF df, const FrameConstants& f, MI live, const VF q[3], const VI b[3], VI cell,
           const MF up[3], const VF inv[3], VI* ds_leaps) {
    const DI di;
    const VI one = hn::Set(di, 1);
    // The byte grid is read a 64-bit word at a byte offset and masked: every padded grid has 8
    // elements of slack past its last one (PaddedLayout::size), so the word stays inside it.
    Gather64(di, reinterpret_cast<const int64_t*>(f.cell_dist), cell, true, &c, nullptr);
    c = hn::And(c, hn::Set(di, 0xFF));
    const VF base = hn::Sub(hn::ConvertTo(df, hn::Sub(c, one)), hn::Set(df, f.cell_slack));
    VF x[3];
    for (int a = 0; a < 3; ++a) {
      const VF room = hn::IfThenElse(up[a], hn::Sub(hn::ConvertTo(df, hn::Add(b[a], one)), q[a]),
                                     hn::Sub(q[a], hn::ConvertTo(df, b[a])));
      x[a] = hn::Mul(hn::Add(room, base), inv[a]);
    }
    const VF xm = hn::Min(hn::Min(x[0], x[1]), x[2]);
    k = hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(xm, hn::Set(df, 1.0f))),
                           hn::Add(hn::ConvertTo(di, xm), one));
    const MI at_cap = hn::And(live, hn::Eq(c, hn::Set(di, kCellDistanceCap)));
    if (!hn::AllFalse(di, at_cap)) {
      // Deep in empty space (rare, so one 32-bit gather): Ds at the voxel nearest p_i, in whole
      // steps after the margin.
      const VF half = hn::Set(df, 0.5f);
      const VI near =
          hn::IfThenElseZero(at_cap, GridAt(di, f.grid, hn::ConvertTo(di, hn::Add(q[0], half)),
                                            hn::ConvertTo(di, hn::Add(q[1], half)),
                                            hn::ConvertTo(di, hn::Add(q[2], half))));
      const VI room = hn::Sub(
          hn::And(hn::GatherOffset(di, reinterpret_cast<const int32_t*>(f.ds), hn::Add(near, near)),
                  hn::Set(di, 0xFFFF)),
          hn::Set(di, f.margin_units));
      const VI steps = hn::ShiftRight<kDsUnitsPerStepLog2>(room);
      const MI use = hn::And(hn::And(at_cap, hn::Gt(room, hn::Set(di, kDsUnitsPerStep - 1))),
                             hn::Gt(steps, k));
      k = hn::IfThenElse(use, steps, k);
      *ds_leaps = hn::Add(*ds_leaps, hn::IfThenElseZero(use, one));
    }
  }
};

}  // namespace leapcast::software::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // LEAPCAST_SOFTWARE_LEAP_TRIP_INL_H_
