// The probe's kernels, compiled once per instruction set by Highway's foreach_target; the best
// one the CPU has is picked at run time, as for the renderer's walk (packet_walk.cpp).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "roofline_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "leapcast/perf/roofline_probe.hpp"

HWY_BEFORE_NAMESPACE();
namespace leapcast::perf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The sums wrap: they only keep the loads live, and unsigned lanes make the wrap defined. The
// lanes are added in scalar code because SumOfLanes on AVX-512 calls _mm512_reduce_add_epi64,
// whose signed adds overflow (UBSan reports it) where ours may wrap.
template <class D, class V>
uint64_t LaneSum(D d, V v) {
  HWY_ALIGN uint64_t lanes[hn::MaxLanes(d)];
  hn::Store(v, d, lanes);
  uint64_t s = 0;
  for (size_t k = 0; k < hn::Lanes(d); ++k) s += lanes[k];
  return s;
}

uint64_t StreamSum(const int64_t* data, size_t n) {
  const hn::ScalableTag<uint64_t> d;
  const size_t L = hn::Lanes(d);
  const uint64_t* u = reinterpret_cast<const uint64_t*>(data);
  // Four accumulators so the adds do not serialise on one register.
  auto a0 = hn::Zero(d), a1 = hn::Zero(d), a2 = hn::Zero(d), a3 = hn::Zero(d);
  size_t i = 0;
  for (; i + 4 * L <= n; i += 4 * L) {
    a0 = hn::Add(a0, hn::LoadU(d, u + i));
    a1 = hn::Add(a1, hn::LoadU(d, u + i + L));
    a2 = hn::Add(a2, hn::LoadU(d, u + i + 2 * L));
    a3 = hn::Add(a3, hn::LoadU(d, u + i + 3 * L));
  }
  uint64_t s = LaneSum(d, hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)));
  for (; i < n; ++i) s += u[i];
  return s;
}

uint64_t GatherSum(const int64_t* table, uint64_t mask, const int64_t* base, size_t base_n,
                   size_t count) {
  const hn::ScalableTag<uint64_t> d;
  const hn::RebindToSigned<decltype(d)> di;  // gather indices are signed
  const size_t L = hn::Lanes(d);
  const uint64_t* t = reinterpret_cast<const uint64_t*>(table);
  const auto m = hn::Set(di, int64_t(mask));
  // Independent gathers in flight, as the walk has (its eight corner gathers do not depend on
  // each other).
  auto a0 = hn::Zero(d), a1 = hn::Zero(d), a2 = hn::Zero(d), a3 = hn::Zero(d);
  if (base_n < 4 * L) return 0;
  size_t done = 0;
  for (uint64_t pass = 0; done + 4 * L <= count; ++pass) {
    // A new salt per pass over the base indices keeps the addresses random over the whole table.
    const auto salt = hn::Set(di, int64_t((pass * 0x9E3779B97F4A7C15ull) >> 7));
    for (size_t i = 0; i + 4 * L <= base_n && done + 4 * L <= count; i += 4 * L, done += 4 * L) {
      const auto i0 = hn::And(hn::Xor(hn::LoadU(di, base + i), salt), m);
      const auto i1 = hn::And(hn::Xor(hn::LoadU(di, base + i + L), salt), m);
      const auto i2 = hn::And(hn::Xor(hn::LoadU(di, base + i + 2 * L), salt), m);
      const auto i3 = hn::And(hn::Xor(hn::LoadU(di, base + i + 3 * L), salt), m);
      a0 = hn::Add(a0, hn::GatherIndex(d, t, i0));
      a1 = hn::Add(a1, hn::GatherIndex(d, t, i1));
      a2 = hn::Add(a2, hn::GatherIndex(d, t, i2));
      a3 = hn::Add(a3, hn::GatherIndex(d, t, i3));
    }
  }
  return LaneSum(d, hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)));
}

float FmaChains(size_t iters, float mf, float cf) {
  const hn::ScalableTag<float> d;
  const auto m = hn::Set(d, mf), c = hn::Set(d, cf);
  // Eight chains cover the FMA latency (4 cycles) times two FMA ports.
  auto a0 = hn::Set(d, 1.0f), a1 = hn::Set(d, 1.1f), a2 = hn::Set(d, 1.2f), a3 = hn::Set(d, 1.3f);
  auto a4 = hn::Set(d, 1.4f), a5 = hn::Set(d, 1.5f), a6 = hn::Set(d, 1.6f), a7 = hn::Set(d, 1.7f);
  for (size_t i = 0; i < iters; ++i) {
    a0 = hn::MulAdd(a0, m, c);
    a1 = hn::MulAdd(a1, m, c);
    a2 = hn::MulAdd(a2, m, c);
    a3 = hn::MulAdd(a3, m, c);
    a4 = hn::MulAdd(a4, m, c);
    a5 = hn::MulAdd(a5, m, c);
    a6 = hn::MulAdd(a6, m, c);
    a7 = hn::MulAdd(a7, m, c);
  }
  const auto s =
      hn::Add(hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)), hn::Add(hn::Add(a4, a5), hn::Add(a6, a7)));
  return hn::GetLane(hn::SumOfLanes(d, s));
}

size_t GatherElements() {
  return hn::Lanes(hn::ScalableTag<int64_t>());
}
size_t FloatLanes() {
  return hn::Lanes(hn::ScalableTag<float>());
}
const char* TargetName() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace leapcast::perf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace leapcast::perf {

HWY_EXPORT(StreamSum);
HWY_EXPORT(GatherSum);
HWY_EXPORT(FmaChains);
HWY_EXPORT(GatherElements);
HWY_EXPORT(FloatLanes);
HWY_EXPORT(TargetName);

uint64_t stream_sum(const int64_t* data, size_t n) {
  return HWY_DYNAMIC_DISPATCH(StreamSum)(data, n);
}
uint64_t gather_sum(const int64_t* table, uint64_t mask, const int64_t* base, size_t base_n,
                    size_t count) {
  return HWY_DYNAMIC_DISPATCH(GatherSum)(table, mask, base, base_n, count);
}
float fma_chains(size_t iters, float m, float c) {
  return HWY_DYNAMIC_DISPATCH(FmaChains)(iters, m, c);
}
size_t gather_elements() {
  return HWY_DYNAMIC_DISPATCH(GatherElements)();
}
size_t float_lanes() {
  return HWY_DYNAMIC_DISPATCH(FloatLanes)();
}
const char* target_name() {
  return HWY_DYNAMIC_DISPATCH(TargetName)();
}

}  // namespace leapcast::perf
#endif
