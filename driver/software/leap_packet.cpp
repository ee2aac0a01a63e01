// Compiled once per instruction set by Highway's foreach_target; the best one the CPU has is
// picked at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "leap_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "leap_packet.hpp"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Mirrors RayWalker<..., kLossless, ...>::step in ray_kernel.hpp; keep the two in step. Integer
// comparisons are written as > or < because this Highway (1.0) has no integer >= or <=.
void LeapPacketTrips(const FrameConstants& f, const LeapRays& p) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const hn::Repartition<int64_t, decltype(di)> d64;
  const hn::Half<decltype(di)> dh;
  const size_t lanes = hn::Lanes(df);

  const auto step = hn::Set(df, f.step);
  const auto slack = hn::Set(df, f.cell_slack);
  const auto one_f = hn::Set(df, 1.0f);
  const auto zero_f = hn::Zero(df);
  const auto half = hn::Set(df, 0.5f);
  const auto sy = hn::Set(di, int32_t(f.sy));
  const auto sz = hn::Set(di, int32_t(f.sz));
  const auto zero = hn::Zero(di);
  const auto one = hn::Set(di, 1);
  const auto cap = hn::Set(di, kCellDistanceCap);
  const auto low_byte = hn::Set(di, 0xFF);
  const auto low_word = hn::Set(di, 0xFFFF);
  const auto margin = hn::Set(di, f.margin_units);
  const auto below_unit = hn::Set(di, kDsUnitsPerStep - 1);
  // The grids are read 8 (cell distance) or 4 (Ds) bytes at a byte offset and masked: kPad cells
  // of zeros after the last cell a ray can reach, and the padded slices after those, keep the
  // extra bytes inside the grid.
  const auto* cell_dist64 = reinterpret_cast<const int64_t*>(f.cell_dist);
  const auto* ds = reinterpret_cast<const int32_t*>(f.ds);

  for (size_t b = 0; b < p.count; b += lanes) {
    const size_t e = p.shared_eye ? 0 : b;
    const auto ex = p.shared_eye ? hn::Set(df, p.ex[0]) : hn::Load(df, p.ex + e);
    const auto ey = p.shared_eye ? hn::Set(df, p.ey[0]) : hn::Load(df, p.ey + e);
    const auto ez = p.shared_eye ? hn::Set(df, p.ez[0]) : hn::Load(df, p.ez + e);
    const auto dx = hn::Load(df, p.dx + b), dy = hn::Load(df, p.dy + b),
               dz = hn::Load(df, p.dz + b);
    const auto inv_x = hn::Load(df, p.inv_x + b), inv_y = hn::Load(df, p.inv_y + b),
               inv_z = hn::Load(df, p.inv_z + b);
    const auto pos_x = hn::Gt(dx, zero_f), pos_y = hn::Gt(dy, zero_f), pos_z = hn::Gt(dz, zero_f);
    const auto end = hn::Add(hn::Load(di, p.i1 + b), one);  // i < end: i <= i1
    auto i = hn::Load(di, p.i + b);
    auto iterations = zero, leaps = zero, ds_leaps = zero, samples = zero, skipped = zero;
    auto live = hn::Lt(i, end);
    while (!hn::AllFalse(di, live)) {
      const auto t = hn::Mul(hn::ConvertTo(df, i), step);
      const auto qx = hn::Add(ex, hn::Mul(t, dx));
      const auto qy = hn::Add(ey, hn::Mul(t, dy));
      const auto qz = hn::Add(ez, hn::Mul(t, dz));
      // q > 0 inside the support box, so truncation is floor. Lanes that are done may be
      // anywhere; they read cell 0.
      const auto bx = hn::ConvertTo(di, qx), by = hn::ConvertTo(di, qy), bz = hn::ConvertTo(di, qz);
      auto cell = hn::Add(hn::Add(hn::Mul(bz, sz), hn::Mul(by, sy)), bx);
      cell = hn::IfThenElseZero(live, cell);
      // Two 64-bit gathers, not one of 32-bit lanes: on Zen 4 they take a third of the time
      // (packet_walk.cpp).
      const auto wa = hn::BitCast(
          di, hn::GatherOffset(d64, cell_dist64, hn::PromoteTo(d64, hn::LowerHalf(dh, cell))));
      const auto wb = hn::BitCast(
          di, hn::GatherOffset(d64, cell_dist64, hn::PromoteTo(d64, hn::UpperHalf(dh, cell))));
      const auto c = hn::And(hn::ConcatEven(di, wb, wa), low_byte);
      // detail::cell_leap, axis by axis.
      const auto base = hn::Sub(hn::ConvertTo(df, hn::Sub(c, one)), slack);
      const auto axis = [&](auto pos, auto q, auto corner, auto inv) {
        const auto room = hn::IfThenElse(pos, hn::Sub(hn::ConvertTo(df, hn::Add(corner, one)), q),
                                         hn::Sub(q, hn::ConvertTo(df, corner)));
        return hn::Mul(hn::Add(room, base), inv);
      };
      const auto x = hn::Min(hn::Min(axis(pos_x, qx, bx, inv_x), axis(pos_y, qy, by, inv_y)),
                             axis(pos_z, qz, bz, inv_z));
      auto k = hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(x, one_f)),
                                  hn::Add(hn::ConvertTo(di, x), one));
      const auto at_cap = hn::And(live, hn::Eq(c, cap));
      if (!hn::AllFalse(di, at_cap)) {
        // Deep in empty space: Ds at the voxel nearest p_i, in whole steps after the margin.
        auto near = hn::Add(hn::Add(hn::Mul(hn::ConvertTo(di, hn::Add(qz, half)), sz),
                                    hn::Mul(hn::ConvertTo(di, hn::Add(qy, half)), sy)),
                            hn::ConvertTo(di, hn::Add(qx, half)));
        near = hn::IfThenElseZero(at_cap, near);
        const auto room =
            hn::Sub(hn::And(hn::GatherOffset(di, ds, hn::Add(near, near)), low_word), margin);
        const auto steps = hn::ShiftRight<kDsUnitsPerStepLog2>(room);
        const auto use = hn::And(hn::And(at_cap, hn::Gt(room, below_unit)), hn::Gt(steps, k));
        k = hn::IfThenElse(use, steps, k);
        ds_leaps = hn::Add(ds_leaps, hn::IfThenElseZero(use, one));
      }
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
