// leapcast_skip_unit against skip_address() and skip() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_skip_unit.h"
#include "Vleapcast_skip_unit_leapcast_skip_unit.h"
#include "harness.hpp"
#include "leapcast/dp/skip.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_skip_unit_leapcast_skip_unit;
constexpr int kF = hw::kPosFracBits;
constexpr int kMaxDim = (1 << hw::kDimBits) - 1;

dp::SkipAddressIn random_address_in(Rng& rng) {
  dp::SkipAddressIn in;
  for (int a = 0; a < 3; ++a) {
    const int64_t pick = rng.range(0, 9);
    in.dims[a] = int32_t(pick == 0 ? rng.range(0, 4) : rng.edgy_range(1, kMaxDim));
  }
  for (int a = 0; a < 3; ++a) {
    switch (rng.range(0, 3)) {
      case 0:
        in.pos[a] = int32_t(rng.bits(32));
        break;  // anywhere, mostly far outside
      case 1:   // within a voxel of the volume
        in.pos[a] = int32_t(rng.range(-2 << kF, int64_t(in.dims[a] + 1) << kF));
        break;
      default: {  // on a rounding edge: v + 1/2 exactly, and one unit either side
        const int64_t v = rng.range(-2, in.dims[a] + 1);
        in.pos[a] = int32_t((v << kF) + (1 << (kF - 1)) + rng.range(-1, 1));
      }
    }
  }
  return in;
}

std::vector<dp::SkipAddressIn> boundary_address_ins() {
  std::vector<dp::SkipAddressIn> v;
  const int32_t half = 1 << (kF - 1);
  const int32_t positions[] = {0,         half - 1,  half,    -half,      -half - 1,
                               INT32_MIN, INT32_MAX, 1 << kF, -(1 << kF), 1023 << kF};
  const int32_t dims[] = {0, 1, 2, 3, 1024, kMaxDim};
  for (int32_t d : dims) {
    for (int32_t p : positions) {
      v.push_back({{p, p, p}, {d, d, d}});
      v.push_back({{p, 0, 0}, {d, 1, 2}});
      v.push_back({{int32_t((int64_t(d) << kF) - half - 1), p, half}, {d, d, d}});
      v.push_back({{int32_t((int64_t(d) << kF) - half), p, half}, {d, d, d}});
    }
  }
  return v;
}

TEST(RtlSkipUnit, AddressMatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_address_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_skip_unit> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::ADDR_LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_address_in(rng); },
      [](auto& m, const dp::SkipAddressIn& in) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.pos_i, a, 32, uint32_t(in.pos[a]));
          put_el(m.dims_i, a, hw::kDimBits, uint32_t(in.dims[a]));
        }
      },
      [](auto& m, bool v) { m.addr_valid_i = v; }, [](auto& m) { return m.addr_valid_o != 0; },
      [&](auto& m, const dp::SkipAddressIn& in) {
        const dp::SkipAddressOut ref = dp::skip_address(in, cfg);
        if (bool(m.inside_o) == ref.inside && m.bank_o == ref.bank && m.addr_o == ref.addr) {
          return std::string();
        }
        std::ostringstream os;
        os << "pos " << in.pos[0] << "," << in.pos[1] << "," << in.pos[2] << " dims " << in.dims[0]
           << "," << in.dims[1] << "," << in.dims[2] << ": rtl inside/bank/addr " << int(m.inside_o)
           << "/" << int(m.bank_o) << "/" << m.addr_o << ", model " << ref.inside << "/"
           << int(ref.bank) << "/" << ref.addr;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

dp::SkipIn random_skip_in(Rng& rng) {
  dp::SkipIn in;
  in.mode = dp::LeapMode(rng.range(0, 3));  // 3 is reserved: never leaps
  in.ds_valid = !rng.chance(8);
  in.ds = uint16_t(rng.edgy(hw::kDsBits));
  switch (rng.range(0, 3)) {
    case 0:
      in.margin = uint32_t(rng.edgy(32));
      break;
    case 1:
      in.margin = uint32_t(rng.edgy(hw::kDsBits));
      break;
    default:
      in.margin = uint32_t(std::max<int64_t>(0, int64_t(in.ds) + rng.range(-3, 3)));
  }
  in.inv_step = uint32_t(rng.chance(2) ? rng.edgy(32) : rng.edgy(20));
  return in;
}

std::vector<dp::SkipIn> boundary_skip_ins() {
  std::vector<dp::SkipIn> v;
  const uint16_t ds[] = {0, 1, 63, 64, 65535};
  const uint32_t margins[] = {0, 1, 64, 65534, 65535, 65536, UINT32_MAX};
  const uint32_t inv[] = {0, 1, 1u << 16, (1u << 16) - 1, UINT32_MAX};
  for (int mode = 0; mode < 4; ++mode) {
    for (uint16_t d : ds) {
      for (uint32_t mg : margins) {
        for (uint32_t is : inv) v.push_back({dp::LeapMode(mode), true, d, mg, is});
      }
      v.push_back({dp::LeapMode(mode), false, d, 0, UINT32_MAX});
    }
  }
  return v;
}

TEST(RtlSkipUnit, DecisionMatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_skip_ins();
  Sim<Vleapcast_skip_unit> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_skip_in(rng); },
      [](auto& m, const dp::SkipIn& in) {
        m.mode_i = uint8_t(in.mode);
        m.ds_valid_i = in.ds_valid;
        m.ds_i = in.ds;
        m.margin_i = in.margin;
        m.inv_step_i = in.inv_step;
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [](auto& m, const dp::SkipIn& in) {
        const dp::SkipOut ref = dp::skip(in);
        if (m.advance_o == ref.advance) return std::string();
        std::ostringstream os;
        os << "mode " << int(in.mode) << " ds_valid " << in.ds_valid << " ds " << in.ds
           << " margin " << in.margin << " inv_step " << in.inv_step << ": rtl " << m.advance_o
           << ", model " << ref.advance;
        return os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
