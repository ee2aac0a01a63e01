#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "leapcast/perf/roofline_probe.hpp"

namespace leapcast::perf {
namespace {

TEST(RooflineProbe, StreamSumReadsEveryElement) {
  std::vector<int64_t> v(10007);
  for (size_t i = 0; i < v.size(); ++i) v[i] = int64_t(i * i % 1000) - 300;
  const uint64_t want = uint64_t(std::accumulate(v.begin(), v.end(), int64_t(0)));
  EXPECT_EQ(stream_sum(v.data(), v.size()), want);
}

// The gather kernel gathers exactly the addresses it documents: a scalar replay of its index
// sequence gives the same sum.
TEST(RooflineProbe, GatherSumGathersTheDocumentedAddresses) {
  const uint64_t mask = 1023;
  std::vector<int64_t> table(mask + 1), base(256);
  for (size_t i = 0; i < table.size(); ++i) table[i] = int64_t(i * 7919 % 10009);
  for (size_t i = 0; i < base.size(); ++i) base[i] = int64_t(i * 2654435761u);
  const size_t L = gather_elements();
  ASSERT_GE(L, 1u);
  const size_t count = 3 * base.size() + 8 * L;  // more than one pass over the base indices
  uint64_t want = 0;
  size_t done = 0;
  for (uint64_t pass = 0; done + 4 * L <= count; ++pass) {
    const uint64_t salt = (pass * 0x9E3779B97F4A7C15ull) >> 7;
    for (size_t i = 0; i + 4 * L <= base.size() && done + 4 * L <= count;
         i += 4 * L, done += 4 * L) {
      for (size_t j = 0; j < 4 * L; ++j)
        want += uint64_t(table[(uint64_t(base[i + j]) ^ salt) & mask]);
    }
  }
  EXPECT_EQ(gather_sum(table.data(), mask, base.data(), base.size(), count), want);
  // Too few base indices for one group: nothing gathered, no endless loop.
  EXPECT_EQ(gather_sum(table.data(), mask, base.data(), 1, count), 0u);
}

TEST(RooflineProbe, FmaChainsComputeTheirRecurrence) {
  const size_t iters = 1000;
  const float m = 0.999f, c = 1e-3f;
  double want = 0;
  for (int k = 0; k < 8; ++k) {
    float a = 1.0f + 0.1f * float(k);
    for (size_t i = 0; i < iters; ++i) a = std::fma(a, m, c);
    want += double(a) * double(float_lanes());
  }
  EXPECT_NEAR(fma_chains(iters, m, c), want, 1e-4 * want);
}

TEST(RooflineProbe, ProbeReportsEveryLevelWithFiniteRates) {
  ProbeOptions o;
  o.threads = 2;
  o.stream_bytes = size_t(8) << 20;
  o.gather_tables = {size_t(16) << 10, size_t(1) << 20};
  o.repeats = 1;
  const MachineLimits m = probe_machine(o);
  EXPECT_FALSE(m.target.empty());
  EXPECT_GE(m.float_lanes, m.gather_elements);
  ASSERT_EQ(m.gather.size(), 2u);
  EXPECT_EQ(m.gather[0].table_bytes, size_t(16) << 10);
  for (const GatherLevel& g : m.gather) {
    EXPECT_TRUE(std::isfinite(g.gathers_per_s) && g.gathers_per_s > 0);
    EXPECT_NEAR(g.ns_per_gather * g.gathers_per_s, 1e9, 1.0);
  }
  for (double x : {m.stream_gbs_1t, m.stream_gbs_all, m.fma_gflops_1t, m.gathers_per_s_all}) {
    EXPECT_TRUE(std::isfinite(x) && x > 0) << x;
  }
}

}  // namespace
}  // namespace leapcast::perf
