// Compiled once per instruction set by Highway's foreach_target; the best one the CPU has is
// picked at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "packet_walk.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include <algorithm>
#include <limits>

#include "leap_packet.hpp"
#include "packet_walk.hpp"

// Per target, after foreach_target (it re-includes this file once per instruction set).
#include "walk_step-inl.h"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The walk's lanes: one ray per lane, as many lanes as this target's float vectors hold.
using WalkTag = hn::ScalableTag<float>;
using Walk = WalkLanes<WalkTag>;
using WalkI = hn::RebindToSigned<WalkTag>;
using WalkMask = Walk::MI;
// The lane arrays below, and LaneBits' two bytes, hold at most this many lanes.
constexpr size_t kMaxLanes = kPacketRays;
static_assert(HWY_LANES(float) <= kMaxLanes && kMaxLanes <= 16);

// A mask as one bit per lane.
HWY_INLINE uint32_t LaneBits(WalkMask m) {
  uint8_t bytes[8] = {};
  hn::StoreMaskBits(WalkI(), m, bytes);
  return uint32_t(bytes[0]) | (uint32_t(bytes[1]) << 8);
}

// The queue: the batch's rays with iterations left, packed in batch order, so that lanes take
// them in turn with whole vector loads. kMaxLanes entries of padding after the last ray are empty
// rays (i0 > i1, direction 0) for lanes that find the queue dry.
struct WalkQueue {
  enum { kDx, kDy, kDz, kWx, kWy, kWz, kInvX, kInvY, kInvZ, kFloats };
  enum { kI0, kI1, kSamples, kLeaps, kDsLeaps, kSkipped, kSlot, kInts };
  alignas(64) float wf[kFloats][kWalkBatch + kMaxLanes];
  alignas(64) int32_t wi[kInts][kWalkBatch + kMaxLanes];
  size_t queued = 0;  // rays in the queue
  size_t next = 0;    // the next one no lane has taken
};

// Each finished ray's results, in the order the rays finish, written to their slots at the end.
struct WalkLog {
  enum { kR, kG, kB, kA, kHitT, kFloats };
  enum { kSlot, kFirst, kSamples, kShaded, kLeaps, kDsLeaps, kSkipped, kInts };
  alignas(64) float of[kFloats][kWalkBatch + kMaxLanes];
  alignas(64) int32_t oi[kInts][kWalkBatch + kMaxLanes];
  size_t finished = 0;
};

// Packs the batch's rays with iterations left into the queue. A ray with none (it misses the
// support box, or its leaps took it past the end) gets its results here, with the counts it came
// with.
void QueueRays(WalkBatch& batch, WalkQueue& q) {
  const WalkTag df;
  const WalkI di;
  const size_t lanes = hn::Lanes(df);
  const float* const batch_f[WalkQueue::kFloats] = {batch.dx,    batch.dy,    batch.dz,
                                                    batch.wx,    batch.wy,    batch.wz,
                                                    batch.inv_x, batch.inv_y, batch.inv_z};
  const int32_t* const batch_i[WalkQueue::kInts - 1] = {batch.i0,    batch.i1,       batch.samples,
                                                        batch.leaps, batch.ds_leaps, batch.skipped};
  const auto iota = hn::Iota(di, 0);
  const auto one = hn::Set(di, 1);
  q.queued = 0;
  for (int k = 0; k < batch.n; k += int(lanes)) {
    const WalkMask in_batch = hn::Lt(hn::Add(iota, hn::Set(di, k)), hn::Set(di, batch.n));
    const WalkMask has = hn::And(
        in_batch, hn::Lt(hn::LoadU(di, batch.i0 + k), hn::Add(hn::LoadU(di, batch.i1 + k), one)));
    for (int c = 0; c < WalkQueue::kFloats; ++c) {
      hn::StoreU(hn::Compress(hn::LoadU(df, batch_f[c] + k), hn::RebindMask(df, has)), df,
                 q.wf[c] + q.queued);
    }
    for (int c = 0; c < WalkQueue::kInts - 1; ++c) {
      hn::StoreU(hn::Compress(hn::LoadU(di, batch_i[c] + k), has), di, q.wi[c] + q.queued);
    }
    hn::StoreU(hn::Compress(hn::Add(iota, hn::Set(di, k)), has), di,
               q.wi[WalkQueue::kSlot] + q.queued);
    q.queued += hn::CountTrue(di, has);
    for (uint32_t idle = LaneBits(hn::AndNot(has, in_batch)); idle != 0; idle &= idle - 1) {
      const int s = k + __builtin_ctz(idle);
      batch.r[s] = batch.g[s] = batch.b[s] = batch.a[s] = 0.0f;
      batch.hit_t[s] = 0.0f;
      batch.first_dense[s] = -1;
      batch.iterations[s] = batch.leaps[s] + batch.samples[s];
      batch.shaded[s] = 0;
      batch.hit[s] = batch.terminated[s] = 0;
    }
  }
  for (size_t e = q.queued; e < q.queued + kMaxLanes; ++e) {
    for (auto& field : q.wf) field[e] = 0.0f;
    for (auto& field : q.wi) field[e] = 0;
    q.wi[WalkQueue::kI0][e] = 1;
    q.wi[WalkQueue::kSlot][e] = -1;
  }
  q.next = std::min(lanes, q.queued);
}

// The lanes' first rays, the queue's first vector; the lane state then stays in registers for
// the whole batch.
HWY_INLINE void LoadLanes(const WalkQueue& q, const float* eye, Walk& w, Walk::VI& slot) {
  const WalkTag df;
  const WalkI di;
  using Q = WalkQueue;
  w.ex = hn::Set(df, eye[0]);
  w.ey = hn::Set(df, eye[1]);
  w.ez = hn::Set(df, eye[2]);
  w.dx = hn::LoadU(df, q.wf[Q::kDx]);
  w.dy = hn::LoadU(df, q.wf[Q::kDy]);
  w.dz = hn::LoadU(df, q.wf[Q::kDz]);
  w.wx = hn::LoadU(df, q.wf[Q::kWx]);
  w.wy = hn::LoadU(df, q.wf[Q::kWy]);
  w.wz = hn::LoadU(df, q.wf[Q::kWz]);
  w.inv[0] = hn::LoadU(df, q.wf[Q::kInvX]);
  w.inv[1] = hn::LoadU(df, q.wf[Q::kInvY]);
  w.inv[2] = hn::LoadU(df, q.wf[Q::kInvZ]);
  w.i = hn::LoadU(di, q.wi[Q::kI0]);
  w.end = hn::Add(hn::LoadU(di, q.wi[Q::kI1]), hn::Set(di, 1));  // i < end: i <= i1
  w.samples = hn::LoadU(di, q.wi[Q::kSamples]);
  w.leaps = hn::LoadU(di, q.wi[Q::kLeaps]);
  w.ds_leaps = hn::LoadU(di, q.wi[Q::kDsLeaps]);
  w.skipped = hn::LoadU(di, q.wi[Q::kSkipped]);
  slot = hn::LoadU(di, q.wi[Q::kSlot]);
  w.acc_r = w.acc_g = w.acc_b = w.acc_a = w.hit_t = hn::Zero(df);
  w.first = hn::Set(di, -1);
  w.shaded = hn::Zero(di);
  for (int a = 0; a < 3; ++a) w.up[a] = hn::Gt(a == 0 ? w.dx : a == 1 ? w.dy : w.dz, hn::Zero(df));
  // Every lane with a ray stays live until the queue runs dry, and no address depends on how the
  // previous sample composited: the next trip's loads start while this trip's shading is still
  // in flight.
  w.live = hn::Lt(w.i, w.end);
}

// Logs the finished lanes' results, and hands each the queue's next ray within the same trip:
// finished lane l takes queued ray next + (the number of finished lanes below l), by one lane
// permutation of the queue's next vector per field, so no lane state goes through memory.
HWY_INLINE void RetireLanes(WalkMask done, WalkQueue& q, WalkLog& log, Walk& w, Walk::VI& slot) {
  const WalkTag df;
  const WalkI di;
  const hn::RebindToUnsigned<WalkI> du;
  using Q = WalkQueue;
  using O = WalkLog;
  const auto done_f = hn::RebindMask(df, done);
  const auto out_f = [&](int c, Walk::VF v) {
    hn::StoreU(hn::Compress(v, done_f), df, log.of[c] + log.finished);
  };
  const auto out_i = [&](int c, Walk::VI v) {
    hn::StoreU(hn::Compress(v, done), di, log.oi[c] + log.finished);
  };
  out_f(O::kR, w.acc_r);
  out_f(O::kG, w.acc_g);
  out_f(O::kB, w.acc_b);
  out_f(O::kA, w.acc_a);
  out_f(O::kHitT, w.hit_t);
  out_i(O::kSlot, slot);
  out_i(O::kFirst, w.first);
  out_i(O::kSamples, w.samples);
  out_i(O::kShaded, w.shaded);
  out_i(O::kLeaps, w.leaps);
  out_i(O::kDsLeaps, w.ds_leaps);
  out_i(O::kSkipped, w.skipped);
  const size_t ended = hn::CountTrue(di, done);
  log.finished += ended;
  // Lane l of `below` has the bits of the lanes under it.
  alignas(64) static constexpr uint32_t kBelow[kMaxLanes] = {
      0x0,  0x1,   0x3,   0x7,   0xF,   0x1F,   0x3F,   0x7F,
      0xFF, 0x1FF, 0x3FF, 0x7FF, 0xFFF, 0x1FFF, 0x3FFF, 0x7FFF};
  const auto rank = hn::BitCast(
      di, hn::PopulationCount(hn::And(hn::Set(du, LaneBits(done)), hn::Load(du, kBelow))));
  const auto pick = hn::IndicesFromVec(di, rank);
  const auto take_f = [&](int c, Walk::VF v) {
    return hn::IfThenElse(
        done_f,
        hn::BitCast(df,
                    hn::TableLookupLanes(hn::BitCast(di, hn::LoadU(df, q.wf[c] + q.next)), pick)),
        v);
  };
  const auto take_i = [&](int c, Walk::VI v) {
    return hn::IfThenElse(done, hn::TableLookupLanes(hn::LoadU(di, q.wi[c] + q.next), pick), v);
  };
  // One line per field: the state held as arrays of vectors, so that these could be loops,
  // measured 1.5 % slower.
  w.dx = take_f(Q::kDx, w.dx);
  w.dy = take_f(Q::kDy, w.dy);
  w.dz = take_f(Q::kDz, w.dz);
  w.wx = take_f(Q::kWx, w.wx);
  w.wy = take_f(Q::kWy, w.wy);
  w.wz = take_f(Q::kWz, w.wz);
  w.inv[0] = take_f(Q::kInvX, w.inv[0]);
  w.inv[1] = take_f(Q::kInvY, w.inv[1]);
  w.inv[2] = take_f(Q::kInvZ, w.inv[2]);
  w.i = take_i(Q::kI0, w.i);
  w.end = hn::Add(take_i(Q::kI1, hn::Sub(w.end, hn::Set(di, 1))), hn::Set(di, 1));
  w.samples = take_i(Q::kSamples, w.samples);
  w.leaps = take_i(Q::kLeaps, w.leaps);
  w.ds_leaps = take_i(Q::kDsLeaps, w.ds_leaps);
  w.skipped = take_i(Q::kSkipped, w.skipped);
  slot = take_i(Q::kSlot, slot);
  w.acc_r = hn::IfThenZeroElse(done_f, w.acc_r);
  w.acc_g = hn::IfThenZeroElse(done_f, w.acc_g);
  w.acc_b = hn::IfThenZeroElse(done_f, w.acc_b);
  w.acc_a = hn::IfThenZeroElse(done_f, w.acc_a);
  w.hit_t = hn::IfThenZeroElse(done_f, w.hit_t);
  w.first = hn::IfThenElse(done, hn::Set(di, -1), w.first);
  w.shaded = hn::IfThenZeroElse(done, w.shaded);
  q.next = std::min(q.next + ended, q.queued);
  w.up[0] = hn::Gt(w.dx, hn::Zero(df));
  w.up[1] = hn::Gt(w.dy, hn::Zero(df));
  w.up[2] = hn::Gt(w.dz, hn::Zero(df));
  w.live = hn::Lt(w.i, w.end);
}

// The logged results to their rays' slots. Every iteration leaps or takes a sample position; a
// ray that shaded a sample hit; one whose opacity reached the threshold stopped there (it is
// tested after every composite). Inlined: as a call that uses no vector wider than 128 bits it
// returned without vzeroupper, and GCC emitted none after it either, so the walk left the
// upper halves of the vector registers dirty and the scalar walker's SSE code that ran next on
// the thread paid for it (plain Pure 2.3x slower in `leapcast bench`).
HWY_INLINE void WriteResults(const WalkLog& log, bool ert, float ert_threshold, WalkBatch& batch) {
  using O = WalkLog;
  for (size_t j = 0; j < log.finished; ++j) {
    const int s = log.oi[O::kSlot][j];
    batch.r[s] = log.of[O::kR][j];
    batch.g[s] = log.of[O::kG][j];
    batch.b[s] = log.of[O::kB][j];
    batch.a[s] = log.of[O::kA][j];
    batch.hit_t[s] = log.of[O::kHitT][j];
    batch.first_dense[s] = log.oi[O::kFirst][j];
    batch.iterations[s] = log.oi[O::kLeaps][j] + log.oi[O::kSamples][j];
    batch.samples[s] = log.oi[O::kSamples][j];
    batch.shaded[s] = log.oi[O::kShaded][j];
    batch.leaps[s] = log.oi[O::kLeaps][j];
    batch.ds_leaps[s] = log.oi[O::kDsLeaps][j];
    batch.skipped[s] = log.oi[O::kSkipped][j];
    batch.hit[s] = log.oi[O::kShaded][j] > 0;
    batch.terminated[s] = ert && log.of[O::kA][j] >= ert_threshold;
  }
}

// The walk of one batch: the queue, then trips of every lane (Walk::trip, the walk's one step)
// until the queue runs dry, a finished lane taking the next queued ray within its trip.
template <Shading S, bool kLossless>
void PacketWalkT(const FrameConstants& f, const float* eye, bool ert, WalkBatch& batch) {
  constexpr LeapMode kMode = kLossless ? LeapMode::kLossless : LeapMode::kPure;
  WalkQueue queue;
  WalkLog log;
  QueueRays(batch, queue);
  Walk w;
  Walk::VI slot;
  LoadLanes(queue, eye, w, slot);
  w.reg.reset();
  TripCounts n;
  while (!hn::AllFalse(WalkI(), w.live)) {
    const WalkMask done = w.trip<S, Gradient::kCentral, kMode, false>(f, ert, n);
    if (!hn::AllFalse(WalkI(), done)) RetireLanes(done, queue, log, w, slot);
  }
  batch.trips = n.trips;
  batch.trips_open = n.open;
  batch.trips_dense = n.dense;
  batch.trips_shade = n.shade;
  batch.corner_vectors = n.corner_vectors;
  WriteResults(log, ert, f.ert, batch);
}

void RayDirections(const RaySetup& s, const double* sxs, const double* sys, int n, WalkBatch& b,
                   double* tmin_out, double* tmax_out, int32_t* settled_out) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<int32_t, decltype(dd)> di32;
  const hn::Rebind<float, decltype(dd)> df32;
  const size_t lanes = hn::Lanes(dd);
  const auto one = hn::Set(dd, 1.0);
  const auto zero = hn::Zero(dd);
  const auto inf = hn::Set(dd, std::numeric_limits<double>::infinity());
  const auto inv_step = hn::Set(dd, 1.0 / double(s.step));
  const auto max_index = hn::Set(dd, double(s.max_index));
  const auto max_i32 = hn::Set(di32, s.max_index);
  const auto step32 = hn::Set(df32, s.step);
  for (size_t k = 0; k < size_t(n); k += lanes) {
    const auto sx = hn::Load(dd, sxs + k);
    const auto sy = hn::Load(dd, sys + k);
    hn::Vec<decltype(dd)> w[3];
    hn::Vec<decltype(df32)> d32s[3];
    for (int a = 0; a < 3; ++a) {
      w[a] = hn::Add(hn::Add(hn::Set(dd, s.forward[a]), hn::Mul(sx, hn::Set(dd, s.right[a]))),
                     hn::Mul(sy, hn::Set(dd, s.up[a])));
    }
    // glm::normalize: v * (1 / sqrt(dot(v, v))), the dot summed x, y, z.
    const auto len2 =
        hn::Add(hn::Add(hn::Mul(w[0], w[0]), hn::Mul(w[1], w[1])), hn::Mul(w[2], w[2]));
    const auto inv_len = hn::Div(one, hn::Sqrt(len2));
    auto tmin = zero, tmax = inf;
    auto miss = hn::Ne(zero, zero);
    float* const dws[3] = {b.wx, b.wy, b.wz};
    float* const ds[3] = {b.dx, b.dy, b.dz};
    float* const invs[3] = {b.inv_x, b.inv_y, b.inv_z};
    for (int a = 0; a < 3; ++a) {
      const auto dw = hn::Mul(w[a], inv_len);
      const auto dw32 = hn::DemoteTo(df32, dw);
      const auto d32 = hn::DemoteTo(df32, hn::Mul(dw, hn::Set(dd, s.inv_spacing[a])));
      d32s[a] = d32;
      // detail::inv_axis_advance.
      hn::Store(hn::Div(hn::Set(df32, 1.0f),
                        hn::Mul(step32, hn::Max(hn::Abs(d32), hn::Set(df32, 1e-20f)))),
                df32, invs[a] + k);
      hn::Store(dw32, df32, dws[a] + k);
      hn::Store(d32, df32, ds[a] + k);
      // The box cut, from the float direction as the rays store it.
      const auto e = hn::Set(dd, double(s.eye[a]));
      const auto lo = hn::Set(dd, double(s.lo[a])), hi = hn::Set(dd, double(s.hi[a]));
      const auto d = hn::PromoteTo(dd, d32);
      const auto flat = hn::Eq(d, zero);
      if (!(double(s.eye[a]) > double(s.lo[a]) && double(s.eye[a]) < double(s.hi[a]))) {
        miss = hn::Or(miss, flat);
      }
      const auto inv = hn::Div(one, hn::IfThenElse(flat, one, d));
      const auto t1 = hn::Mul(hn::Sub(lo, e), inv), t2 = hn::Mul(hn::Sub(hi, e), inv);
      const auto near = hn::Min(t1, t2), far = hn::Max(t1, t2);
      tmin = hn::IfThenElse(flat, tmin, hn::Max(tmin, near));
      tmax = hn::IfThenElse(flat, tmax, hn::Min(tmax, far));
    }
    // A miss as an empty cut, which settle_indices turns down.
    tmin = hn::IfThenElse(miss, inf, tmin);
    tmax = hn::IfThenElse(miss, hn::Neg(inf), tmax);
    hn::Store(tmin, dd, tmin_out + k);
    hn::Store(tmax, dd, tmax_out + k);
    // settle_indices' usual outcome, taken here when it holds: the rounded ends are inside the
    // box and their outer neighbours are not. Any other ray is settled by settle_indices.
    const auto first = hn::Ceil(hn::Mul(tmin, inv_step));
    const auto last = hn::Min(hn::Floor(hn::Mul(tmax, inv_step)), max_index);
    const auto cut = hn::And(hn::Le(tmin, tmax), hn::Le(first, max_index));
    const auto i0 = hn::DemoteTo(di32, hn::IfThenElse(cut, first, zero));
    const auto i1 = hn::DemoteTo(di32, hn::IfThenElse(cut, last, zero));
    const auto inside = [&](hn::Vec<decltype(di32)> i) {
      const auto t = hn::Mul(hn::ConvertTo(df32, i), step32);
      auto in = hn::Ne(step32, step32);  // false
      for (int a = 0; a < 3; ++a) {
        const auto q = hn::Add(hn::Set(df32, s.eye[a]), hn::Mul(t, d32s[a]));
        const auto ok =
            hn::And(hn::Gt(q, hn::Set(df32, s.lo[a])), hn::Lt(q, hn::Set(df32, s.hi[a])));
        in = a == 0 ? ok : hn::And(in, ok);
      }
      return in;
    };
    const auto one32 = hn::Set(di32, 1);
    // Masks of double lanes cannot be rebound to float lanes directly: through a 0/1 vector.
    const auto cut32 = hn::RebindMask(
        df32, hn::Eq(hn::DemoteTo(di32, hn::IfThenElseZero(cut, hn::Set(dd, 1.0))), one32));
    const auto first_out = hn::Or(hn::RebindMask(df32, hn::Eq(i0, hn::Zero(di32))),
                                  hn::Not(inside(hn::Sub(i0, one32))));
    const auto last_out =
        hn::Or(hn::RebindMask(df32, hn::Eq(i1, max_i32)), hn::Not(inside(hn::Add(i1, one32))));
    const auto ordered = hn::RebindMask(df32, hn::Lt(i0, hn::Add(i1, one32)));
    const auto ok = hn::And(hn::And(cut32, ordered),
                            hn::And(hn::And(inside(i0), inside(i1)), hn::And(first_out, last_out)));
    hn::Store(i0, di32, b.i0 + k);
    hn::Store(i1, di32, b.i1 + k);
    hn::Store(hn::IfThenElseZero(hn::RebindMask(di32, ok), one32), di32, settled_out + k);
  }
}

template <bool kLossless>
void PacketWalkMode(const FrameConstants& f, const float* eye, int shading, bool ert,
                    WalkBatch& batch) {
  switch (Shading(shading)) {
    case Shading::kNone:
      return PacketWalkT<Shading::kNone, kLossless>(f, eye, ert, batch);
    case Shading::kDiffuse:
      return PacketWalkT<Shading::kDiffuse, kLossless>(f, eye, ert, batch);
    case Shading::kPhong:
      return PacketWalkT<Shading::kPhong, kLossless>(f, eye, ert, batch);
  }
}

void PacketWalk(const FrameConstants& f, const float* eye, int shading, bool ert, bool lossless,
                WalkBatch& batch) {
  if (lossless) return PacketWalkMode<true>(f, eye, shading, ert, batch);
  PacketWalkMode<false>(f, eye, shading, ert, batch);
}

size_t PacketWalkLanes() {
  return hn::Lanes(hn::ScalableTag<float>());
}

}  // namespace leapcast::software::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace leapcast::software {

HWY_EXPORT(PacketWalk);
HWY_EXPORT(RayDirections);
HWY_EXPORT(PacketWalkLanes);

size_t packet_walk_lanes() {
  return HWY_DYNAMIC_DISPATCH(PacketWalkLanes)();
}

void ray_directions(const RaySetup& s, const double* sx, const double* sy, int n, WalkBatch& b,
                    double* tmin, double* tmax, int32_t* settled) {
  HWY_DYNAMIC_DISPATCH(RayDirections)(s, sx, sy, n, b, tmin, tmax, settled);
}

void packet_walk(const FrameConstants& f, const float eye[3], Shading shading, bool ert,
                 bool lossless, WalkBatch& batch) {
  HWY_DYNAMIC_DISPATCH(PacketWalk)(f, eye, int(shading), ert, lossless, batch);
}

}  // namespace leapcast::software
#endif
