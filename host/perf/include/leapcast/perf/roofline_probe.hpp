// This machine's limits, measured: the roofline a software frame is priced against
// (`leapcast bench --roofline`, docs/performance.md).
//
// Three small kernels, each compiled for every instruction set Highway knows and dispatched to
// the best one this CPU has, the same way the renderer's walk is:
//  - stream: a sequential read of a buffer far larger than the caches (memory bandwidth);
//  - gather: the walk's own load, 64-bit GatherIndex of Lanes(int64) elements at random
//    addresses inside a table of a given size (one figure per cache level and for memory);
//  - fma: independent chains of vector multiply-adds (peak single-precision arithmetic).
// Each is timed several times and the median kept; a benchmark, so nothing here is asserted
// about time. The kernels return what they computed so that tests can check they did the work.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace leapcast::perf {

// The kernels themselves (dispatched); exposed for tests.
uint64_t stream_sum(const int64_t* data, size_t n);
// Gathers table[(base[i % base_n] ^ salt(pass)) & mask] for `count` indices; returns the sum of
// what it gathered. `mask` + 1 is the table size in elements, a power of two.
uint64_t gather_sum(const int64_t* table, uint64_t mask, const int64_t* base, size_t base_n,
                    size_t count);
// `iters` rounds over 8 independent vector chains acc = acc * m + c; returns their lane sum.
float fma_chains(size_t iters, float m, float c);
// Elements per hardware gather and float lanes per vector, as dispatched here.
size_t gather_elements();
size_t float_lanes();
const char* target_name();

struct GatherLevel {
  size_t table_bytes = 0;
  double gathers_per_s = 0;  // hardware gather instructions per second, per thread
  double ns_per_gather = 0;
};

struct MachineLimits {
  std::string target;  // Highway's instruction set
  size_t gather_elements = 0, float_lanes = 0;
  int threads = 1;
  double stream_gbs_1t = 0, stream_gbs_all = 0;  // sequential read, one thread and all threads
  double fma_gflops_1t = 0;                      // single precision, 2 flops per lane per FMA
  std::vector<GatherLevel> gather;               // one thread, by table size
  double gathers_per_s_all = 0;                  // all threads, the smallest table (the ceiling)
};

struct ProbeOptions {
  int threads = 2;
  size_t stream_bytes = size_t(1) << 30;
  std::vector<size_t> gather_tables{size_t(16) << 10, size_t(256) << 10, size_t(4) << 20,
                                    size_t(64) << 20, size_t(1) << 30};
  int repeats = 5;
};

MachineLimits probe_machine(const ProbeOptions& o);

}  // namespace leapcast::perf
