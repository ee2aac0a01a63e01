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
#include "leap_trip-inl.h"

HWY_BEFORE_NAMESPACE();
namespace leapcast::software::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Mirrors RayWalker<S, Gradient::kCentral, LeapMode::kLossless, kErt>::step and detail::sample in
// ray_kernel.hpp (and the leap trips of leap_packet.cpp); keep them in step. Each lerp is
// a + t * (b - a), each clamp and min the scalar one on finite values. Integer comparisons are
// written as > or < because this Highway (1.0) has no integer >= or <=.
//
// Every table is read with 64-bit gathers (Gather64 in leap_trip-inl.h): a record, an {r, g} LUT
// pair, or two adjacent entries of the alpha, blue or specular table per word.
template <Shading S, bool kLossless>
void PacketWalkT(const FrameConstants& f, const float* eye, bool ert, WalkBatch& batch) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  using VF = hn::Vec<decltype(df)>;
  using VI = hn::Vec<decltype(di)>;
  using MI = hn::Mask<decltype(di)>;
  constexpr size_t kMaxLanes = kPacketRays;
  // The lane arrays below, and lane_bits' two bytes, hold at most that many lanes.
  static_assert(HWY_LANES(float) <= kMaxLanes && kMaxLanes <= 16);
  const size_t lanes = hn::Lanes(df);

  const VF ex = hn::Set(df, eye[0]), ey = hn::Set(df, eye[1]), ez = hn::Set(df, eye[2]);
  const VF step = hn::Set(df, f.step);
  const VF one_f = hn::Set(df, 1.0f);
  const VF zero_f = hn::Zero(df);
  const VF ert_v = hn::Set(df, f.ert);
  const VF gs0 = hn::Set(df, f.grad_scale[0]), gs1 = hn::Set(df, f.grad_scale[1]),
           gs2 = hn::Set(df, f.grad_scale[2]);
  const VF ka = hn::Set(df, f.ka), kd = hn::Set(df, f.kd);
  const VF spec_scale = hn::Set(df, float(kSpecularTable));
  const VI spec_last = hn::Set(di, kSpecularTable - 1);
  const VI zero = hn::Zero(di), one = hn::Set(di, 1);
  const auto* records = reinterpret_cast<const int64_t*>(f.vox);  // one record per word
  const auto* lut = reinterpret_cast<const int64_t*>(f.lut);      // {r, g}, {b, a} per entry
  const auto* specular = reinterpret_cast<const int64_t*>(f.specular);
  // The corners' record offsets from the cell's lowest corner, in trilinear4's order.
  const int32_t sy = f.grid.sy, sz = f.grid.sz;
  const int32_t corner[8] = {0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1};

  // A mask as one bit per lane.
  const auto lane_bits = [&](MI m) {
    uint8_t bytes[8] = {};
    hn::StoreMaskBits(di, m, bytes);
    return uint32_t(bytes[0]) | (uint32_t(bytes[1]) << 8);
  };
  const auto gather = [&](const int64_t* base, VI at, bool bytes, VI* lo, VI* hi) {
    Gather64(di, base, at, bytes, lo, hi);
  };
  const auto lerp = [](VF a, VF b, VF t) { return hn::Add(a, hn::Mul(t, hn::Sub(b, a))); };
  const auto low16 = [&](VI w) {
    return hn::ConvertTo(df, hn::ShiftRight<16>(hn::ShiftLeft<16>(w)));
  };
  const auto high16 = [&](VI w) { return hn::ConvertTo(df, hn::ShiftRight<16>(w)); };

  // The rays with iterations left, packed in batch order, so that lanes take them in turn with
  // whole vector loads; a ray with none (it misses the support box, or its leaps took it past the
  // end) keeps the counts it came with. kMaxLanes entries of padding after the last ray are empty
  // rays (i0 > i1, direction 0) for lanes that find the queue dry.
  enum { kDx, kDy, kDz, kWx, kWy, kWz, kInvX, kInvY, kInvZ, kWorkFloats };
  enum { kI0, kI1, kSamples, kLeaps, kDsLeaps, kSkipped, kSlot, kWorkInts };
  alignas(64) float wf[kWorkFloats][kWalkBatch + kMaxLanes];
  alignas(64) int32_t wi[kWorkInts][kWalkBatch + kMaxLanes];
  const float* const batch_f[kWorkFloats] = {batch.dx,    batch.dy,    batch.dz,
                                             batch.wx,    batch.wy,    batch.wz,
                                             batch.inv_x, batch.inv_y, batch.inv_z};
  const int32_t* const batch_i[kWorkInts - 1] = {batch.i0,    batch.i1,       batch.samples,
                                                 batch.leaps, batch.ds_leaps, batch.skipped};
  const VI iota = hn::Iota(di, 0);
  size_t queued = 0;
  for (int k = 0; k < batch.n; k += int(lanes)) {
    const MI in_batch = hn::Lt(hn::Add(iota, hn::Set(di, k)), hn::Set(di, batch.n));
    const MI has = hn::And(
        in_batch, hn::Lt(hn::LoadU(di, batch.i0 + k), hn::Add(hn::LoadU(di, batch.i1 + k), one)));
    for (int c = 0; c < kWorkFloats; ++c) {
      hn::StoreU(hn::Compress(hn::LoadU(df, batch_f[c] + k), hn::RebindMask(df, has)), df,
                 wf[c] + queued);
    }
    for (int c = 0; c < kWorkInts - 1; ++c) {
      hn::StoreU(hn::Compress(hn::LoadU(di, batch_i[c] + k), has), di, wi[c] + queued);
    }
    hn::StoreU(hn::Compress(hn::Add(iota, hn::Set(di, k)), has), di, wi[kSlot] + queued);
    queued += hn::CountTrue(di, has);
    for (uint32_t idle = lane_bits(hn::AndNot(has, in_batch)); idle != 0; idle &= idle - 1) {
      const int s = k + __builtin_ctz(idle);
      batch.r[s] = batch.g[s] = batch.b[s] = batch.a[s] = 0.0f;
      batch.hit_t[s] = 0.0f;
      batch.first_dense[s] = -1;
      batch.iterations[s] = batch.leaps[s] + batch.samples[s];
      batch.shaded[s] = 0;
      batch.hit[s] = batch.terminated[s] = 0;
    }
  }
  for (size_t e = queued; e < queued + kMaxLanes; ++e) {
    for (auto& field : wf) field[e] = 0.0f;
    for (auto& field : wi) field[e] = 0;
    wi[kI0][e] = 1;
    wi[kSlot][e] = -1;
  }

  // Each finished ray's results, in the order the rays finish, written to their slots at the end.
  enum { kR, kG, kB, kA, kHitT, kDoneFloats };
  enum { kOutSlot, kFirst, kOutSamples, kShaded, kOutLeaps, kOutDsLeaps, kOutSkipped, kDoneInts };
  alignas(64) float of[kDoneFloats][kWalkBatch + kMaxLanes];
  alignas(64) int32_t oi[kDoneInts][kWalkBatch + kMaxLanes];
  size_t finished = 0;

  // Lane state, in registers for the whole batch: a lane whose ray ends takes the next queued
  // ray within the same trip, by a lane permutation of the queue's next vector, so no lane state
  // goes through memory.
  VF dx = hn::LoadU(df, wf[kDx]), dy = hn::LoadU(df, wf[kDy]), dz = hn::LoadU(df, wf[kDz]);
  VF wx = hn::LoadU(df, wf[kWx]), wy = hn::LoadU(df, wf[kWy]), wz = hn::LoadU(df, wf[kWz]);
  VF inv[3] = {hn::LoadU(df, wf[kInvX]), hn::LoadU(df, wf[kInvY]), hn::LoadU(df, wf[kInvZ])};
  VF acc_r = zero_f, acc_g = zero_f, acc_b = zero_f, acc_a = zero_f, hit_t = zero_f;
  VI i = hn::LoadU(di, wi[kI0]), i1 = hn::LoadU(di, wi[kI1]);
  VI first = hn::Set(di, -1), samples = hn::LoadU(di, wi[kSamples]), shaded = zero,
     leaps = hn::LoadU(di, wi[kLeaps]), ds_leaps = hn::LoadU(di, wi[kDsLeaps]),
     skipped = hn::LoadU(di, wi[kSkipped]), slot = hn::LoadU(di, wi[kSlot]);
  size_t next = std::min(lanes, queued);
  hn::Mask<decltype(df)> up[3] = {hn::Gt(dx, zero_f), hn::Gt(dy, zero_f), hn::Gt(dz, zero_f)};
  VI end = hn::Add(i1, one);  // i < end: i <= i1
  // The lanes with a ray. Every one of them stays live until the queue runs dry, and no address
  // depends on how the previous sample composited: the next trip's loads start while this trip's
  // shading is still in flight.
  MI live = hn::Lt(i, end);
  // Lane l of `below` has the bits of the lanes under it, for the permutation that hands the
  // queue's next rays, in order, to the finished lanes.
  const hn::RebindToUnsigned<decltype(di)> du;
  alignas(64) uint32_t below_bits[kMaxLanes];
  for (size_t l = 0; l < kMaxLanes; ++l) below_bits[l] = (1u << l) - 1u;
  const auto below = hn::Load(du, below_bits);
  uint64_t trips = 0, trips_open = 0, trips_dense = 0, trips_shade = 0;
  while (!hn::AllFalse(di, live)) {
    ++trips;
    MI stop = hn::Lt(zero, zero);  // none
    const VF t = hn::Mul(hn::ConvertTo(df, i), step);
    const VF qx = hn::Add(ex, hn::Mul(t, dx));
    const VF qy = hn::Add(ey, hn::Mul(t, dy));
    const VF qz = hn::Add(ez, hn::Mul(t, dz));
    // q > 0 inside the support box, so truncation is floor. Empty lanes read cell 0.
    const VF q[3] = {qx, qy, qz};
    const VI bx = hn::ConvertTo(di, qx), by = hn::ConvertTo(di, qy), bz = hn::ConvertTo(di, qz);
    const VI low[3] = {bx, by, bz};  // the cell's lowest corner
    // The cell's record index; empty lanes read cell 0.
    const VI cell = hn::IfThenElseZero(live, GridAt(di, f.grid, bx, by, bz));
    MI dense, leap, stay;
    VI k = zero;
    // Each corner's record: {v, dx} in the low word, {dy, dz} in the high one. Edges along x
    // first, then y, then z, as trilinear4. vmax is the cell maximum: the corners are exactly
    // the voxels cell_max is the maximum of.
    VF e_v[4], e_x[4], e_y[4], e_z[4];
    VI vmax = zero;
    const VF fx = hn::Sub(qx, hn::ConvertTo(df, bx));
    const VF fy = hn::Sub(qy, hn::ConvertTo(df, by));
    const VF fz = hn::Sub(qz, hn::ConvertTo(df, bz));
    const auto read_corners = [&](VI base) {
      for (int e = 0; e < 4; ++e) {
        VI a_lo, a_hi, b_lo, b_hi;
        gather(records + corner[2 * e], base, false, &a_lo, &a_hi);
        gather(records + corner[2 * e + 1], base, false, &b_lo, &b_hi);
        const VI va = hn::ShiftRight<16>(hn::ShiftLeft<16>(a_lo));
        const VI vb = hn::ShiftRight<16>(hn::ShiftLeft<16>(b_lo));
        vmax = hn::Max(vmax, hn::Max(va, vb));
        e_v[e] = lerp(hn::ConvertTo(df, va), hn::ConvertTo(df, vb), fx);
        e_x[e] = lerp(high16(a_lo), high16(b_lo), fx);
        if constexpr (S != Shading::kNone) {
          e_y[e] = lerp(low16(a_hi), low16(b_hi), fx);
          e_z[e] = lerp(high16(a_hi), high16(b_hi), fx);
        }
      }
    };
    if constexpr (kLossless) {
      // The corners first, in every live lane: their maximum is the cell maximum, and cell
      // distance 0 is exactly cell_max > transparent_max, so they decide which lanes may see
      // something. The cell distance is read only when some lane's cell is transparent (it may
      // leap), which most trips at the wall are not: those skip its gathers and the leap length.
      read_corners(cell);
      dense = hn::And(live, hn::Gt(vmax, hn::Set(di, f.transparent_max)));
      const MI open = hn::AndNot(dense, live);
      leap = hn::Lt(zero, zero);  // none
      if (!hn::AllFalse(di, open)) {
        ++trips_open;
        const LeapTrip<decltype(df)> trip(df, f, open, q, low, cell, up, inv, &ds_leaps);
        k = trip.k;
        leap = hn::And(open, hn::Gt(k, one));
      }
      stay = hn::AndNot(leap, live);
    } else {
      // Pure (and the Z-buffer method's rays from their start): every trip samples, and the
      // cell maximum decides whether the cell may be visible, as detail::sample does.
      VI cmax;
      gather(reinterpret_cast<const int64_t*>(f.cell_max), hn::Add(cell, cell), true, &cmax,
             nullptr);
      leap = hn::Lt(zero, zero);  // none
      stay = live;
      dense =
          hn::And(live, hn::Gt(hn::And(cmax, hn::Set(di, 0xFFFF)), hn::Set(di, f.transparent_max)));
    }
    leaps = hn::Add(leaps, hn::IfThenElseZero(leap, one));
    skipped = hn::Add(skipped, hn::IfThenElseZero(leap, hn::Min(k, hn::Sub(end, i))));
    samples = hn::Add(samples, hn::IfThenElseZero(stay, one));
    if (!hn::AllFalse(di, dense)) {
      ++trips_dense;
      first = hn::IfThenElse(hn::And(dense, hn::Lt(first, zero)), i, first);
      if constexpr (!kLossless) read_corners(hn::IfThenElseZero(dense, cell));
      const auto across = [&](const VF* e) {
        return lerp(lerp(e[0], e[1], fy), lerp(e[2], e[3], fy), fz);
      };
      const VF value = across(e_v);
      const VF s = hn::Min(hn::Max(value, zero_f), hn::ConvertTo(df, vmax));
      const VI si = hn::IfThenElseZero(dense, hn::ConvertTo(di, s));
      const VF sf = hn::Sub(s, hn::ConvertTo(df, si));
      const VI la = hn::Add(si, si);  // LUT word index of entry si's {r, g}
      const VI lb = hn::Add(la, hn::Set(di, 2));
      VI aa_a, aa_b;  // alpha of entries si and si + 1
      const VI si4 = hn::ShiftLeft<2>(si);
      gather(reinterpret_cast<const int64_t*>(f.lut_alpha), si4, true, &aa_a, &aa_b);
      const VF alpha = lerp(hn::BitCast(df, aa_a), hn::BitCast(df, aa_b), sf);
      const MI shade = hn::And(dense, hn::RebindMask(di, hn::Gt(alpha, zero_f)));
      if (!hn::AllFalse(di, shade)) {
        ++trips_shade;
        const MI first_hit = hn::And(shade, hn::Eq(shaded, zero));
        hit_t = hn::IfThenElse(hn::RebindMask(df, first_hit), t, hit_t);
        shaded = hn::Add(shaded, hn::IfThenElseZero(shade, one));
        VI r_a, g_a, r_b, g_b;
        gather(lut, la, false, &r_a, &g_a);
        gather(lut, lb, false, &r_b, &g_b);
        VF r = lerp(hn::BitCast(df, r_a), hn::BitCast(df, r_b), sf);
        VF g = lerp(hn::BitCast(df, g_a), hn::BitCast(df, g_b), sf);
        VI ba_a, ba_b;
        gather(reinterpret_cast<const int64_t*>(f.lut_blue), si4, true, &ba_a, &ba_b);
        VF b = lerp(hn::BitCast(df, ba_a), hn::BitCast(df, ba_b), sf);
        if constexpr (S != Shading::kNone) {
          const VF gx = hn::Mul(across(e_x), gs0);
          const VF gy = hn::Mul(across(e_y), gs1);
          const VF gz = hn::Mul(across(e_z), gs2);
          const VF g2 = hn::Add(hn::Add(hn::Mul(gx, gx), hn::Mul(gy, gy)), hn::Mul(gz, gz));
          const VF dot = hn::Add(hn::Add(hn::Mul(gx, wx), hn::Mul(gy, wy)), hn::Mul(gz, wz));
          const auto lit = hn::Gt(g2, zero_f);  // a flat neighbourhood faces the light
          const VF cosine =
              hn::IfThenElse(lit, hn::Min(hn::Div(hn::Abs(dot), hn::Sqrt(g2)), one_f), one_f);
          const VF light = hn::Add(ka, hn::Mul(kd, cosine));
          r = hn::Mul(r, light);
          g = hn::Mul(g, light);
          b = hn::Mul(b, light);
          if constexpr (S == Shading::kPhong) {
            const VF xs = hn::Mul(cosine, spec_scale);
            const VI j = hn::IfThenElseZero(shade, hn::Min(hn::ConvertTo(di, xs), spec_last));
            VI s0, s1;  // entries j and j + 1
            gather(specular, hn::ShiftLeft<2>(j), true, &s0, &s1);
            const VF spec =
                lerp(hn::BitCast(df, s0), hn::BitCast(df, s1), hn::Sub(xs, hn::ConvertTo(df, j)));
            r = hn::Add(r, spec);
            g = hn::Add(g, spec);
            b = hn::Add(b, spec);
          }
          r = hn::Min(r, one_f);
          g = hn::Min(g, one_f);
          b = hn::Min(b, one_f);
        }
        const auto shade_f = hn::RebindMask(df, shade);
        const VF w = hn::Mul(hn::Sub(one_f, acc_a), alpha);
        acc_r = hn::IfThenElse(shade_f, hn::Add(acc_r, hn::Mul(w, r)), acc_r);
        acc_g = hn::IfThenElse(shade_f, hn::Add(acc_g, hn::Mul(w, g)), acc_g);
        acc_b = hn::IfThenElse(shade_f, hn::Add(acc_b, hn::Mul(w, b)), acc_b);
        acc_a = hn::IfThenElse(shade_f, hn::Add(acc_a, w), acc_a);
        if (ert) {
          const MI stops = hn::And(shade, hn::RebindMask(di, hn::Ge(acc_a, ert_v)));
          stop = hn::Or(stop, stops);
        }
      }
    }
    i = hn::Add(i, hn::IfThenElse(leap, k, hn::IfThenElseZero(stay, one)));
    const MI done = hn::And(live, hn::Or(stop, hn::Not(hn::Lt(i, end))));
    if (hn::AllFalse(di, done)) continue;
    const auto done_f = hn::RebindMask(df, done);
    // Every trip leaps or takes a sample; a ray that shaded a sample hit; one whose opacity
    // reached the threshold stopped there (it is tested after every composite). Those are
    // derived when the results go to their slots.
    const auto out_f = [&](int c, VF v) {
      hn::StoreU(hn::Compress(v, done_f), df, of[c] + finished);
    };
    const auto out_i = [&](int c, VI v) {
      hn::StoreU(hn::Compress(v, done), di, oi[c] + finished);
    };
    out_f(kR, acc_r);
    out_f(kG, acc_g);
    out_f(kB, acc_b);
    out_f(kA, acc_a);
    out_f(kHitT, hit_t);
    out_i(kOutSlot, slot);
    out_i(kFirst, first);
    out_i(kOutSamples, samples);
    out_i(kShaded, shaded);
    out_i(kOutLeaps, leaps);
    out_i(kOutDsLeaps, ds_leaps);
    out_i(kOutSkipped, skipped);
    const size_t ended = hn::CountTrue(di, done);
    finished += ended;
    // Finished lane l takes queued ray next + (the number of finished lanes below l).
    const auto rank =
        hn::BitCast(di, hn::PopulationCount(hn::And(hn::Set(du, lane_bits(done)), below)));
    const auto pick = hn::IndicesFromVec(di, rank);
    const auto take_f = [&](int c, VF v) {
      return hn::IfThenElse(
          done_f,
          hn::BitCast(df, hn::TableLookupLanes(hn::BitCast(di, hn::LoadU(df, wf[c] + next)), pick)),
          v);
    };
    const auto take_i = [&](int c, VI v) {
      return hn::IfThenElse(done, hn::TableLookupLanes(hn::LoadU(di, wi[c] + next), pick), v);
    };
    // One line per field: the state held as arrays of vectors, so that these could be loops,
    // measured 1.5 % slower.
    dx = take_f(kDx, dx);
    dy = take_f(kDy, dy);
    dz = take_f(kDz, dz);
    wx = take_f(kWx, wx);
    wy = take_f(kWy, wy);
    wz = take_f(kWz, wz);
    inv[0] = take_f(kInvX, inv[0]);
    inv[1] = take_f(kInvY, inv[1]);
    inv[2] = take_f(kInvZ, inv[2]);
    i = take_i(kI0, i);
    i1 = take_i(kI1, i1);
    samples = take_i(kSamples, samples);
    leaps = take_i(kLeaps, leaps);
    ds_leaps = take_i(kDsLeaps, ds_leaps);
    skipped = take_i(kSkipped, skipped);
    slot = take_i(kSlot, slot);
    acc_r = hn::IfThenZeroElse(done_f, acc_r);
    acc_g = hn::IfThenZeroElse(done_f, acc_g);
    acc_b = hn::IfThenZeroElse(done_f, acc_b);
    acc_a = hn::IfThenZeroElse(done_f, acc_a);
    hit_t = hn::IfThenZeroElse(done_f, hit_t);
    first = hn::IfThenElse(done, hn::Set(di, -1), first);
    shaded = hn::IfThenZeroElse(done, shaded);
    next = std::min(next + ended, queued);
    up[0] = hn::Gt(dx, zero_f);
    up[1] = hn::Gt(dy, zero_f);
    up[2] = hn::Gt(dz, zero_f);
    end = hn::Add(i1, one);
    live = hn::Lt(i, end);
  }
  batch.trips = trips;
  batch.trips_open = trips_open;
  batch.trips_dense = trips_dense;
  batch.trips_shade = trips_shade;
  for (size_t j = 0; j < finished; ++j) {
    const int s = oi[kOutSlot][j];
    batch.r[s] = of[kR][j];
    batch.g[s] = of[kG][j];
    batch.b[s] = of[kB][j];
    batch.a[s] = of[kA][j];
    batch.hit_t[s] = of[kHitT][j];
    batch.first_dense[s] = oi[kFirst][j];
    batch.iterations[s] = oi[kOutLeaps][j] + oi[kOutSamples][j];
    batch.samples[s] = oi[kOutSamples][j];
    batch.shaded[s] = oi[kShaded][j];
    batch.leaps[s] = oi[kOutLeaps][j];
    batch.ds_leaps[s] = oi[kOutDsLeaps][j];
    batch.skipped[s] = oi[kOutSkipped][j];
    batch.hit[s] = oi[kShaded][j] > 0;
    batch.terminated[s] = ert && of[kA][j] >= f.ert;
  }
}

void RayDirections(const RaySetup& s, const int32_t* xs, const int32_t* ys, int n, WalkBatch& b,
                   double* tmin_out, double* tmax_out, int32_t* settled_out) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<int32_t, decltype(dd)> di32;
  const hn::Rebind<float, decltype(dd)> df32;
  const size_t lanes = hn::Lanes(dd);
  const auto half = hn::Set(dd, 0.5), two = hn::Set(dd, 2.0), one = hn::Set(dd, 1.0);
  const auto width = hn::Set(dd, s.width), height = hn::Set(dd, s.height);
  const auto tan = hn::Set(dd, s.tan_half_fov), aspect = hn::Set(dd, s.aspect);
  const auto zero = hn::Zero(dd);
  const auto inf = hn::Set(dd, std::numeric_limits<double>::infinity());
  const auto inv_step = hn::Set(dd, 1.0 / double(s.step));
  const auto max_index = hn::Set(dd, double(s.max_index));
  const auto max_i32 = hn::Set(di32, s.max_index);
  const auto step32 = hn::Set(df32, s.step);
  for (size_t k = 0; k < size_t(n); k += lanes) {
    const auto x = hn::PromoteTo(dd, hn::Load(di32, xs + k));
    const auto y = hn::PromoteTo(dd, hn::Load(di32, ys + k));
    const auto sx =
        hn::Mul(hn::Mul(hn::Sub(hn::Div(hn::Mul(two, hn::Add(x, half)), width), one), tan), aspect);
    const auto sy = hn::Mul(hn::Sub(one, hn::Div(hn::Mul(two, hn::Add(y, half)), height)), tan);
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

void ray_directions(const RaySetup& s, const int32_t* x, const int32_t* y, int n, WalkBatch& b,
                    double* tmin, double* tmax, int32_t* settled) {
  HWY_DYNAMIC_DISPATCH(RayDirections)(s, x, y, n, b, tmin, tmax, settled);
}

void packet_walk(const FrameConstants& f, const float eye[3], Shading shading, bool ert,
                 bool lossless, WalkBatch& batch) {
  HWY_DYNAMIC_DISPATCH(PacketWalk)(f, eye, int(shading), ert, lossless, batch);
}

}  // namespace leapcast::software
#endif
