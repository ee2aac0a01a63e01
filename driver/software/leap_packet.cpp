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

// One vector of rays in the leap trips: their state, held in registers across trips.
template <class DF>
struct LeapLanes {
  using DI = hn::RebindToSigned<DF>;
  using VF = hn::Vec<DF>;
  using VI = hn::Vec<DI>;
  hn::Vec<DF> ex, ey, ez, dx, dy, dz, inv[3];
  hn::Mask<DF> up[3];
  VI end, i, iterations, leaps, ds_leaps, samples, skipped;
  hn::Mask<DI> live;

  HWY_INLINE void load(DF df, const LeapRays& p, size_t b) {
    const DI di;
    const size_t e = p.shared_eye ? 0 : b;
    ex = p.shared_eye ? hn::Set(df, p.ex[0]) : hn::Load(df, p.ex + e);
    ey = p.shared_eye ? hn::Set(df, p.ey[0]) : hn::Load(df, p.ey + e);
    ez = p.shared_eye ? hn::Set(df, p.ez[0]) : hn::Load(df, p.ez + e);
    dx = hn::Load(df, p.dx + b);
    dy = hn::Load(df, p.dy + b);
    dz = hn::Load(df, p.dz + b);
    inv[0] = hn::Load(df, p.inv_x + b);
    inv[1] = hn::Load(df, p.inv_y + b);
    inv[2] = hn::Load(df, p.inv_z + b);
    const auto zero_f = hn::Zero(df);
    up[0] = hn::Gt(dx, zero_f);
    up[1] = hn::Gt(dy, zero_f);
    up[2] = hn::Gt(dz, zero_f);
    end = hn::Add(hn::Load(di, p.i1 + b), hn::Set(di, 1));  // i < end: i <= i1
    i = hn::Load(di, p.i + b);
    iterations = leaps = ds_leaps = samples = skipped = hn::Zero(di);
    live = hn::Lt(i, end);
  }
  HWY_INLINE bool any() const { return !hn::AllFalse(DI(), live); }
  HWY_INLINE void trip(DF df, const FrameConstants& f) {
    const DI di;
    const auto one = hn::Set(di, 1), zero = hn::Zero(di);
    const auto t = hn::Mul(hn::ConvertTo(df, i), hn::Set(df, f.step));
    const VF q[3] = {hn::Add(ex, hn::Mul(t, dx)), hn::Add(ey, hn::Mul(t, dy)),
                     hn::Add(ez, hn::Mul(t, dz))};
    // q > 0 inside the support box, so truncation is floor. Lanes that are done may be
    // anywhere; they read cell 0.
    const VI cb[3] = {ConvertInRange(di, q[0]), ConvertInRange(di, q[1]), ConvertInRange(di, q[2])};
    const auto cell = hn::IfThenElseZero(live, GridAt(di, f.grid, cb[0], cb[1], cb[2]));
    const LeapTrip<DF> lt(df, f, live, q, cb, cell, up, inv, &ds_leaps);
    const auto leap = hn::And(live, hn::Gt(lt.k, one));
    const auto transparent = hn::AndNot(leap, hn::And(live, hn::Gt(lt.c, zero)));
    const auto moved = hn::Or(leap, transparent);
    iterations = hn::Add(iterations, hn::IfThenElseZero(moved, one));
    leaps = hn::Add(leaps, hn::IfThenElseZero(leap, one));
    samples = hn::Add(samples, hn::IfThenElseZero(transparent, one));
    skipped = hn::Add(skipped, hn::IfThenElseZero(leap, hn::Min(lt.k, hn::Sub(end, i))));
    i = hn::Add(i, hn::IfThenElse(leap, lt.k, hn::IfThenElseZero(transparent, one)));
    live = hn::And(moved, hn::Lt(i, end));
  }
  HWY_INLINE void store(const LeapRays& p, size_t b) const {
    const DI di;
    hn::Store(i, di, p.i + b);
    hn::Store(iterations, di, p.iterations + b);
    hn::Store(leaps, di, p.leaps + b);
    hn::Store(ds_leaps, di, p.ds_leaps + b);
    hn::Store(samples, di, p.samples + b);
    hn::Store(skipped, di, p.skipped + b);
  }
};

// The leap trips of the lossless walk, with its leap decision (LeapTrip, walk_step-inl.h), up to
// each ray's first sample. Integer comparisons are written as > or < because this Highway (1.0)
// has no integer >= or <=.
//
// Four vectors of rays at a time, their trips interleaved: a trip is one chain of dependent
// operations (position, cell, cell distance gather, leap length, next position), so one vector
// leaves the core waiting on that chain's latency; independent chains fill the wait. Each vector
// takes exactly the trips it takes alone, so every ray and count is unchanged. Measured on the
// colon frame (`leapcast bench --roofline`'s view, 512², 2 threads): this kernel's CPU time per
// frame 13.9-16.7 ms with one vector, 9.3 with two, 8.5 with four.
void LeapPacketTrips(const FrameConstants& f, const LeapRays& p) {
  const hn::ScalableTag<float> df;
  const size_t lanes = hn::Lanes(df);
  uint64_t trips = 0;
  constexpr size_t kGroups = 4;  // vectors in flight
  LeapLanes<decltype(df)> g[kGroups];
  for (size_t b = 0; b < p.count; b += kGroups * lanes) {
    for (size_t k = 0; k < kGroups; ++k) {
      if (b + k * lanes < p.count) {
        g[k].load(df, p, b + k * lanes);
      } else {
        g[k].live = hn::FirstN(hn::RebindToSigned<decltype(df)>(), 0);
      }
    }
    for (;;) {
      bool any = false;
      for (size_t k = 0; k < kGroups; ++k) {
        if (g[k].any()) {
          any = true;
          ++trips;
          g[k].trip(df, f);
        }
      }
      if (!any) break;
    }
    for (size_t k = 0; k < kGroups; ++k) {
      if (b + k * lanes < p.count) g[k].store(p, b + k * lanes);
    }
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
