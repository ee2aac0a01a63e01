#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <random>
#include <thread>

#include "leapcast/perf/roofline_probe.hpp"

namespace leapcast::perf {

namespace {

// A buffer of int64, first touched by the thread that will read it (its own pages, its own node).
struct Buffer {
  std::unique_ptr<int64_t[]> data;
  size_t n = 0;
  explicit Buffer(size_t elements) : data(new int64_t[elements]), n(elements) {
    for (size_t i = 0; i < n; ++i) data[i] = int64_t(i * 2654435761u);
  }
};

double seconds_of(const auto& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Runs fn(thread) on `threads` threads at once; returns the wall time of the slowest.
double timed_parallel(int threads, const auto& fn) {
  return seconds_of([&] {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back([&, t] { fn(t); });
    fn(0);
    for (auto& th : pool) th.join();
  });
}

// Random base indices for gather_sum; a few thousand, so that they stay in L1 themselves.
std::vector<int64_t> random_indices(size_t n) {
  std::mt19937_64 rng(12345);
  std::vector<int64_t> v(n);
  for (auto& x : v) x = int64_t(rng() >> 1);
  return v;
}

// Keeps results observable, so the compiler cannot drop a kernel whose value is unused.
volatile uint64_t g_sink = 0;

}  // namespace

MachineLimits probe_machine(const ProbeOptions& o) {
  MachineLimits m;
  m.target = target_name();
  m.gather_elements = gather_elements();
  m.float_lanes = float_lanes();
  m.threads = std::max(1, o.threads);
  const int reps = std::max(1, o.repeats);

  // Memory bandwidth: each thread reads its own share of one large buffer.
  {
    const size_t per = o.stream_bytes / sizeof(int64_t) / size_t(m.threads);
    std::vector<std::unique_ptr<Buffer>> bufs(size_t(m.threads));
    timed_parallel(m.threads, [&](int t) { bufs[size_t(t)] = std::make_unique<Buffer>(per); });
    std::vector<double> one, all;
    for (int r = 0; r < reps; ++r) {
      one.push_back(seconds_of([&] { g_sink = g_sink + stream_sum(bufs[0]->data.get(), per); }));
      all.push_back(timed_parallel(m.threads, [&](int t) {
        g_sink = g_sink + stream_sum(bufs[size_t(t)]->data.get(), per);
      }));
    }
    m.stream_gbs_1t = double(per * sizeof(int64_t)) / median(one) / 1e9;
    m.stream_gbs_all = double(per * sizeof(int64_t)) * m.threads / median(all) / 1e9;
  }

  // Peak arithmetic: 8 chains x lanes x 2 flops per round.
  {
    const size_t iters = size_t(20) << 20;
    std::vector<double> t;
    for (int r = 0; r < reps; ++r) {
      t.push_back(
          seconds_of([&] { g_sink = g_sink + uint64_t(fma_chains(iters, 0.999f, 1e-3f)); }));
    }
    m.fma_gflops_1t = double(iters) * 8.0 * double(m.float_lanes) * 2.0 / median(t) / 1e9;
  }

  // Gathers, one thread per table size, then all threads on the smallest table: the gather
  // ceiling of the roofline (every address in L1).
  const std::vector<int64_t> base = random_indices(4096);
  const size_t per_call = size_t(1) << 24;  // elements gathered per timed call
  size_t shared_table = 0;
  for (size_t bytes : o.gather_tables) {
    size_t elems = 1;
    while (elems * 2 * sizeof(int64_t) <= bytes) elems *= 2;
    const Buffer table(elems);
    g_sink = g_sink + gather_sum(table.data.get(), elems - 1, base.data(), base.size(), 1 << 16);
    std::vector<double> t;
    for (int r = 0; r < reps; ++r) {
      t.push_back(seconds_of([&] {
        g_sink =
            g_sink + gather_sum(table.data.get(), elems - 1, base.data(), base.size(), per_call);
      }));
    }
    GatherLevel g;
    g.table_bytes = elems * sizeof(int64_t);
    g.gathers_per_s = double(per_call / m.gather_elements) / median(t);
    g.ns_per_gather = 1e9 / g.gathers_per_s;
    m.gather.push_back(g);
    if (shared_table == 0) shared_table = elems;
  }
  if (shared_table) {
    std::vector<std::unique_ptr<Buffer>> tables(size_t(m.threads));
    timed_parallel(m.threads,
                   [&](int t) { tables[size_t(t)] = std::make_unique<Buffer>(shared_table); });
    std::vector<double> t;
    for (int r = 0; r < reps; ++r) {
      t.push_back(timed_parallel(m.threads, [&](int th) {
        g_sink = g_sink + gather_sum(tables[size_t(th)]->data.get(), shared_table - 1, base.data(),
                                     base.size(), per_call);
      }));
    }
    m.gathers_per_s_all = double(per_call / m.gather_elements) * m.threads / median(t);
  }
  return m;
}

}  // namespace leapcast::perf
