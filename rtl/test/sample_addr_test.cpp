// leapcast_sample_addr against sample_address() of model/datapath.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "Vleapcast_sample_addr.h"
#include "Vleapcast_sample_addr_leapcast_sample_addr.h"
#include "harness.hpp"
#include "leapcast/dp/address.hpp"

namespace leapcast::rtl_test {
namespace {

using Unit = Vleapcast_sample_addr_leapcast_sample_addr;
constexpr int kF = hw::kPosFracBits;
constexpr int kMaxDim = (1 << hw::kDimBits) - 1;
constexpr int kIntBits = hw::kPosWordBits - hw::kPosFracBits;

dp::AddressIn random_in(Rng& rng) {
  dp::AddressIn in;
  for (int a = 0; a < 3; ++a) {
    in.dims[a] = int32_t(rng.chance(10) ? rng.range(0, 4) : rng.edgy_range(1, kMaxDim));
    switch (rng.range(0, 3)) {
      case 0:
        in.pos[a] = int32_t(rng.bits(32));
        break;
      case 1:
        in.pos[a] = int32_t(rng.range(-2 << kF, int64_t(in.dims[a] + 1) << kF));
        break;
      default: {  // on a cell corner or one unit off it, at the volume faces
        const int64_t v =
            rng.chance(2) ? rng.range(-2, 1) : rng.range(in.dims[a] - 2, in.dims[a] + 1);
        in.pos[a] = int32_t((v << kF) + rng.range(-1, 1));
      }
    }
  }
  return in;
}

std::vector<dp::AddressIn> boundary_ins() {
  std::vector<dp::AddressIn> v;
  const int32_t positions[] = {0,
                               -1,
                               1,
                               -(1 << kF),
                               (1 << kF) - 1,
                               INT32_MIN,
                               INT32_MAX,
                               -(1 << kF) + 1,
                               1023 << kF,
                               (1024 << kF) - 1};
  const int32_t dims[] = {0, 1, 2, 3, 1023, 1024, kMaxDim};
  for (int32_t d : dims) {
    for (int32_t p : positions) {
      v.push_back({{p, p, p}, {d, d, d}});
      v.push_back({{p, -1, (d - 1) << kF}, {d, 2, d}});
      v.push_back({{(d - 1) << kF, p, ((d - 1) << kF) + 1}, {d, d, d}});
    }
  }
  return v;
}

TEST(RtlSampleAddr, MatchesDatapath) {
  Rng rng(test_seed());
  const auto edges = boundary_ins();
  const dp::DatapathConfig cfg;
  Sim<Vleapcast_sample_addr> sim;
  const uint64_t n = edges.size() + vector_count(2'000'000);
  const uint64_t done = stream(
      sim, n, Unit::LATENCY,
      [&](uint64_t k) { return k < edges.size() ? edges[k] : random_in(rng); },
      [](auto& m, const dp::AddressIn& in) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.pos_i, a, 32, uint32_t(in.pos[a]));
          put_el(m.dims_i, a, hw::kDimBits, uint32_t(in.dims[a]));
        }
      },
      [](auto& m, bool v) { m.valid_i = v; }, [](auto& m) { return m.valid_o != 0; },
      [&](auto& m, const dp::AddressIn& in) {
        const dp::AddressOut ref = dp::sample_address(in, cfg);
        std::ostringstream os;
        for (int a = 0; a < 3; ++a) {
          const int64_t base = sign_extend(get_el(m.base_o, a, kIntBits), kIntBits);
          const uint64_t w = get_el(m.w_o, a, hw::kWeightBits);
          if (base != ref.base[a]) os << " base[" << a << "] " << base << " vs " << ref.base[a];
          if (w != ref.w[a]) os << " w[" << a << "] " << w << " vs " << ref.w[a];
        }
        if (m.parity_o != ref.parity)
          os << " parity " << int(m.parity_o) << " vs " << int(ref.parity);
        for (int b = 0; b < 8; ++b) {
          const bool valid = (m.bank_valid_o >> b) & 1;
          const uint64_t addr = get_el(m.bank_addr_o, b, 32);
          if (valid != ref.bank_valid[b] || addr != ref.bank_addr[b]) {
            os << " bank " << b << " valid/addr " << valid << "/" << addr << " vs "
               << ref.bank_valid[b] << "/" << ref.bank_addr[b];
          }
        }
        if (os.str().empty()) return std::string();
        return "pos " + std::to_string(in.pos[0]) + "," + std::to_string(in.pos[1]) + "," +
               std::to_string(in.pos[2]) + " dims " + std::to_string(in.dims[0]) + "," +
               std::to_string(in.dims[1]) + "," + std::to_string(in.dims[2]) + ":" + os.str();
      });
  EXPECT_EQ(done, n);
}

}  // namespace
}  // namespace leapcast::rtl_test
