// Shared test-bench plumbing for the Verilated units: clocking, packed-port field access, the
// replayable seed and the streaming equivalence loop. Header-only; tests only.
#pragma once

#include <verilated.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "leapcast/vl/ports.hpp"

namespace leapcast::rtl_test {

// The seed of this test: LEAPCAST_SEED if set, else a fresh one. Printed either way so that a
// failure can be replayed with LEAPCAST_SEED=<seed>.
inline uint64_t test_seed() {
  uint64_t seed = 0;
  if (const char* env = std::getenv("LEAPCAST_SEED")) {
    seed = std::strtoull(env, nullptr, 0);
  } else {
    std::random_device rd;
    seed = (uint64_t(rd()) << 32) | rd();
  }
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::printf("[ seed     ] %s.%s LEAPCAST_SEED=%llu\n", info ? info->test_suite_name() : "?",
              info ? info->name() : "?", static_cast<unsigned long long>(seed));
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

// Random values that hit the edges of a field often: a quarter of the draws are one of the
// boundary values, the rest uniform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  uint64_t bits(int n) { return n >= 64 ? gen_() : gen_() & ((uint64_t(1) << n) - 1); }
  int64_t range(int64_t lo, int64_t hi) {  // inclusive
    return lo + int64_t(gen_() % uint64_t(hi - lo + 1));
  }
  bool chance(int one_in) { return gen_() % uint64_t(one_in) == 0; }
  // n-bit unsigned with edges 0, 1, max-1, max.
  uint64_t edgy(int n) {
    const uint64_t max = n >= 64 ? ~uint64_t(0) : (uint64_t(1) << n) - 1;
    switch (gen_() % 16) {
      case 0:
        return 0;
      case 1:
        return 1 & max;
      case 2:
        return max;
      case 3:
        return max - 1;
      default:
        return bits(n);
    }
  }
  // Signed value in [lo, hi] with the edges and zero.
  int64_t edgy_range(int64_t lo, int64_t hi) {
    switch (gen_() % 16) {
      case 0:
        return lo;
      case 1:
        return hi;
      case 2:
        return lo <= 0 && hi >= 0 ? 0 : lo;
      case 3:
        return lo + 1 <= hi ? lo + 1 : lo;
      case 4:
        return hi - 1 >= lo ? hi - 1 : hi;
      default:
        return range(lo, hi);
    }
  }
  std::mt19937_64& engine() { return gen_; }

 private:
  std::mt19937_64 gen_;
};

using vl::get;
using vl::get_el;
using vl::put;
using vl::put_el;
using vl::sign_extend;

// One Verilated model with its own context, reset, and a clock that the test advances.
template <class M>
class Sim {
 public:
  Sim() : ctx_(std::make_unique<VerilatedContext>()) {
    ctx_->fatalOnError(true);
    m_ = std::make_unique<M>(ctx_.get());
    m_->clk_i = 0;
    m_->rst_ni = 0;
    m_->eval();
    tick();
    m_->rst_ni = 1;
    m_->eval();
    cycles_ = 0;
  }
  ~Sim() {
    // Verilator 5.006 unregisters a model's scopes through the thread's current context.
    Verilated::threadContextp(ctx_.get());
    m_->final();
    m_.reset();
  }
  M& m() { return *m_; }
  // One rising edge: inputs set before it are sampled; registered outputs change after it.
  void tick() {
    m_->clk_i = 0;
    m_->eval();
    m_->clk_i = 1;
    m_->eval();
    ++cycles_;
  }
  uint64_t cycles() const { return cycles_; }

 private:
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;
  uint64_t cycles_ = 0;
};

// Streams transactions through one channel, one per cycle, and checks each result against the
// reference in order. gen(k) makes transaction k; drive(m, in) sets the channel's inputs;
// set_valid(m, bool) / valid_out(m) are the channel's handshake; check(m, in) compares the outputs
// with the reference and returns an empty string or the mismatch. Also checks the latency.
// Returns the number of transactions checked; stops after 10 mismatches.
template <class M, class Gen, class Drive, class SetValid, class ValidOut, class Check>
uint64_t stream(Sim<M>& sim, uint64_t n, int latency, Gen gen, Drive drive, SetValid set_valid,
                ValidOut valid_out, Check check) {
  using In = std::invoke_result_t<Gen, uint64_t>;
  struct Pending {
    In in;
    uint64_t cycle;
    uint64_t index;
  };
  std::deque<Pending> pending;
  uint64_t issued = 0, checked = 0, failures = 0;
  while (checked < n) {
    if (issued < n) {
      In in = gen(issued);
      drive(sim.m(), in);
      set_valid(sim.m(), true);
      pending.push_back({std::move(in), sim.cycles(), issued});
      ++issued;
    } else {
      set_valid(sim.m(), false);
    }
    sim.tick();
    if (valid_out(sim.m())) {
      if (pending.empty()) {
        ADD_FAILURE() << "valid_o without a transaction in flight";
        return checked;
      }
      const Pending& p = pending.front();
      if (sim.cycles() - p.cycle != uint64_t(latency)) {
        ADD_FAILURE() << "transaction " << p.index << " took " << sim.cycles() - p.cycle
                      << " cycles, LATENCY is " << latency;
        return checked;
      }
      const std::string why = check(sim.m(), p.in);
      if (!why.empty()) {
        ADD_FAILURE() << "transaction " << p.index << ": " << why;
        if (++failures >= 10) return checked;
      }
      pending.pop_front();
      ++checked;
    } else if (!pending.empty() && sim.cycles() - pending.front().cycle > uint64_t(latency)) {
      ADD_FAILURE() << "transaction " << pending.front().index << " never came out";
      return checked;
    }
  }
  return checked;
}

// How many random vectors a channel gets: LEAPCAST_RTL_VECTORS overrides the default.
inline uint64_t vector_count(uint64_t dflt) {
  if (const char* env = std::getenv("LEAPCAST_RTL_VECTORS")) return std::strtoull(env, nullptr, 0);
  return dflt;
}

}  // namespace leapcast::rtl_test
