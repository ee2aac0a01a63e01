// rtl_bridge_throughput: transactions per second of every bridge class, one transaction per
// eval() call and streamed through eval_batch(). Prints one line per unit channel.
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "leapcast/rtl/units.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <class Bridge, class In>
void measure(const char* name, const std::vector<In>& in) {
  Bridge single, batched;
  const size_t n_single = in.size() / 8;
  auto t0 = Clock::now();
  for (size_t i = 0; i < n_single; ++i) (void)single.eval(in[i]);
  auto t1 = Clock::now();
  const auto out = batched.eval_batch(in);
  auto t2 = Clock::now();
  const double s1 = std::chrono::duration<double>(t1 - t0).count();
  const double s2 = std::chrono::duration<double>(t2 - t1).count();
  std::printf(
      "%-20s latency %2d  eval %9.0f tx/s (%6.2f Mcycles/s)  batch %10.0f tx/s "
      "(%6.2f Mcycles/s)\n",
      name, single.latency(), double(n_single) / s1, double(single.cycles()) / s1 / 1e6,
      double(out.size()) / s2, double(batched.cycles()) / s2 / 1e6);
}

}  // namespace

int main() {
  using namespace leapcast;
  std::mt19937_64 rng(1);
  constexpr size_t kN = 400000;
  auto u = [&](uint32_t hi) { return uint32_t(rng() % (uint64_t(hi) + 1)); };

  std::vector<dp::SkipAddressIn> sa(kN);
  for (auto& x : sa)
    x = {{int32_t(u(100 << 16)), int32_t(u(100 << 16)), int32_t(u(100 << 16))}, {100, 100, 100}};
  measure<rtl::RtlSkipAddress>("skip_address", sa);
  std::vector<dp::SkipIn> sk(kN);
  for (auto& x : sk) x = {dp::LeapMode::kLossless, true, uint16_t(u(65535)), 200, 30000};
  measure<rtl::RtlSkip>("skip", sk);
  std::vector<dp::AddressIn> ad(kN);
  for (auto& x : ad)
    x = {{int32_t(u(100 << 16)), int32_t(u(100 << 16)), int32_t(u(100 << 16))}, {101, 101, 101}};
  measure<rtl::RtlSampleAddress>("sample_address", ad);
  std::vector<dp::TrilinearIn> tr(kN);
  for (auto& x : tr) {
    for (auto& c : x.corners) c = uint16_t(u(4095));
    x.w = {uint16_t(u(1023)), uint16_t(u(1023)), uint16_t(u(1023))};
    x.out_frac_bits = 8;
  }
  measure<rtl::RtlTrilinear>("trilinear", tr);
  std::vector<dp::GradCellIn> gc(kN);
  for (size_t i = 0; i < kN; ++i) gc[i] = {tr[i].corners, tr[i].w};
  measure<rtl::RtlGradientCell>("gradient_cell", gc);
  std::vector<dp::GradCentralIn> gce(kN);
  for (auto& x : gce)
    x = {{u(1 << 20), u(1 << 20), u(1 << 20)}, {u(1 << 20), u(1 << 20), u(1 << 20)}};
  measure<rtl::RtlGradientCentral>("gradient_central", gce);
  std::vector<uint32_t> li(kN);
  for (auto& x : li) x = u(1 << 20);
  measure<rtl::RtlLutIndex>("lut_index", li);
  std::vector<uint64_t> lw(kN);
  for (auto& x : lw) x = rng();
  measure<rtl::RtlClassify>("classify", lw);
  std::vector<dp::ShadeCosIn> sc(kN);
  for (auto& x : sc) {
    x.g = {int32_t(u(1 << 20)) - (1 << 19), int32_t(u(1 << 20)) - (1 << 19), int32_t(u(1000))};
    x.grad_scale = {65536, 65536, 32768};
    x.light = {0, 46341, -46341};
  }
  measure<rtl::RtlShadeCosine>("shade_cosine", sc);
  std::vector<dp::ShadeIn> sh(kN);
  for (auto& x : sh) {
    x.mode = dp::ShadeMode::kPhong;
    x.rgba = {u(65535), u(65535), u(65535), u(65535)};
    x.cos = u(65536);
    x.spec_lo = u(65536);
    x.spec_hi = u(65536);
    x.spec_frac = uint8_t(u(63));
    x.ka = 1229;
    x.kd = 2458;
    x.ks = 1638;
  }
  measure<rtl::RtlShade>("shade", sh);
  std::vector<dp::CompositeIn> co(kN);
  for (auto& x : co) {
    x.acc.a = u(65536);
    x.acc.r = x.acc.g = x.acc.b = x.acc.a / 2;
    x.sample = {u(65535), u(65535), u(65535), u(65535)};
    x.ert = true;
    x.ert_threshold = 62259;
  }
  measure<rtl::RtlComposite>("composite", co);
  std::vector<dp::Acc> px(kN);
  for (auto& x : px) x = {u(65536), u(65536), u(65536), u(65536)};
  measure<rtl::RtlPixel>("pixel_of", px);
  return 0;
}
