// Compiled once per instruction set by Highway's foreach_target; the best one the CPU has is
// picked at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "leap_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "leap_packet.hpp"

// Per target, after foreach_target (it re-includes this file once per instruction set).
#include "walk_step-inl.h"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The leap trips of the lossless walk, with its leap decision (LeapTrip, walk_step-inl.h), up to
// each ray's first sample. Integer comparisons are written as > or < because this Highway (1.0)
// has no integer >= or <=.
void LeapPacketTrips(const FrameConstants& f, const LeapRays& p) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const size_t lanes = hn::Lanes(df);

  const auto step = hn::Set(df, f.step);
  const auto zero_f = hn::Zero(df);
  const auto zero = hn::Zero(di);
  const auto one = hn::Set(di, 1);

  uint64_t trips = 0;
  for (size_t b = 0; b < p.count; b += lanes) {
    const size_t e = p.shared_eye ? 0 : b;
    const auto ex = p.shared_eye ? hn::Set(df, p.ex[0]) : hn::Load(df, p.ex + e);
    const auto ey = p.shared_eye ? hn::Set(df, p.ey[0]) : hn::Load(df, p.ey + e);
    const auto ez = p.shared_eye ? hn::Set(df, p.ez[0]) : hn::Load(df, p.ez + e);
    const auto dx = hn::Load(df, p.dx + b), dy = hn::Load(df, p.dy + b),
               dz = hn::Load(df, p.dz + b);
    const decltype(dx) inv[3] = {hn::Load(df, p.inv_x + b), hn::Load(df, p.inv_y + b),
                                 hn::Load(df, p.inv_z + b)};
    const hn::Mask<decltype(df)> up[3] = {hn::Gt(dx, zero_f), hn::Gt(dy, zero_f),
                                          hn::Gt(dz, zero_f)};
    const auto end = hn::Add(hn::Load(di, p.i1 + b), one);  // i < end: i <= i1
    auto i = hn::Load(di, p.i + b);
    auto iterations = zero, leaps = zero, ds_leaps = zero, samples = zero, skipped = zero;
    auto live = hn::Lt(i, end);
    while (!hn::AllFalse(di, live)) {
      ++trips;
      const auto t = hn::Mul(hn::ConvertTo(df, i), step);
      const auto qx = hn::Add(ex, hn::Mul(t, dx));
      const auto qy = hn::Add(ey, hn::Mul(t, dy));
      const auto qz = hn::Add(ez, hn::Mul(t, dz));
      // q > 0 inside the support box, so truncation is floor. Lanes that are done may be
      // anywhere; they read cell 0.
      const decltype(qx) q[3] = {qx, qy, qz};
      const decltype(i) cb[3] = {hn::ConvertTo(di, qx), hn::ConvertTo(di, qy),
                                 hn::ConvertTo(di, qz)};
      const auto cell = hn::IfThenElseZero(live, GridAt(di, f.grid, cb[0], cb[1], cb[2]));
      const LeapTrip<decltype(df)> trip(df, f, live, q, cb, cell, up, inv, &ds_leaps);
      const auto c = trip.c, k = trip.k;
      const auto leap = hn::And(live, hn::Gt(k, one));
      const auto transparent = hn::AndNot(leap, hn::And(live, hn::Gt(c, zero)));
      const auto moved = hn::Or(leap, transparent);
      iterations = hn::Add(iterations, hn::IfThenElseZero(moved, one));
      leaps = hn::Add(leaps, hn::IfThenElseZero(leap, one));
      samples = hn::Add(samples, hn::IfThenElseZero(transparent, one));
      skipped = hn::Add(skipped, hn::IfThenElseZero(leap, hn::Min(k, hn::Sub(end, i))));
      i = hn::Add(i, hn::IfThenElse(leap, k, hn::IfThenElseZero(transparent, one)));
      live = hn::And(moved, hn::Lt(i, end));
    }
    hn::Store(i, di, p.i + b);
    hn::Store(iterations, di, p.iterations + b);
    hn::Store(leaps, di, p.leaps + b);
    hn::Store(ds_leaps, di, p.ds_leaps + b);
    hn::Store(samples, di, p.samples + b);
    hn::Store(skipped, di, p.skipped + b);
  }
  if (p.trips) *p.trips += trips;
}

const char* TargetName() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace leapcast::software::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace leapcast::software {

HWY_EXPORT(LeapPacketTrips);
HWY_EXPORT(TargetName);

void leap_packet(const FrameConstants& f, const LeapRays& p) {
  HWY_DYNAMIC_DISPATCH(LeapPacketTrips)(f, p);
}

const char* leap_packet_target() {
  return HWY_DYNAMIC_DISPATCH(TargetName)();
}

}  // namespace leapcast::software
#endif
