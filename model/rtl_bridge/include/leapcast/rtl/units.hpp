// The Verilated SystemVerilog datapath units behind the signatures of the model/datapath unit
// functions, so that a caller (the SystemC model, tests) can swap a function for its RTL.
//
// Each class wraps one channel of one unit (one datapath function). eval() is transaction-level:
// it drives the inputs, clocks the model until the result comes out (the unit's LATENCY cycles)
// and returns it. eval_batch() streams N transactions, one per cycle, so N results cost
// N + LATENCY cycles. The RTL is built at the default widths: a DatapathConfig other than the
// default, or an input outside the port ranges the RTL documents, throws std::invalid_argument.
// Every object owns its own Verilated model and context; none is shared between threads.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/composite.hpp"
#include "leapcast/dp/config.hpp"
#include "leapcast/dp/gradient.hpp"
#include "leapcast/dp/interpolate.hpp"
#include "leapcast/dp/shade.hpp"
#include "leapcast/dp/skip.hpp"

namespace leapcast::rtl {

namespace detail {
class Channel;
}

// What every wrapped channel shares: its clock, its latency and its optional waveform.
class RtlChannel {
 public:
  RtlChannel(const RtlChannel&) = delete;
  RtlChannel& operator=(const RtlChannel&) = delete;
  RtlChannel(RtlChannel&&) noexcept;
  RtlChannel& operator=(RtlChannel&&) noexcept;
  ~RtlChannel();

  uint64_t cycles() const;        // clock cycles simulated so far
  uint64_t transactions() const;  // results returned so far
  int latency() const;            // the channel's LATENCY localparam
  // Dumps every following cycle to an FST file (viewable in GTKWave) until destruction.
  void enable_trace(const std::string& path);

 protected:
  explicit RtlChannel(std::unique_ptr<detail::Channel> ch);
  std::unique_ptr<detail::Channel> ch_;
};

class RtlSkipAddress : public RtlChannel {  // leapcast_skip_unit, address channel
 public:
  RtlSkipAddress();
  dp::SkipAddressOut eval(const dp::SkipAddressIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::SkipAddressOut> eval_batch(std::span<const dp::SkipAddressIn> in,
                                             const dp::DatapathConfig& cfg = {});
};

class RtlSkip : public RtlChannel {  // leapcast_skip_unit, decision channel
 public:
  RtlSkip();
  dp::SkipOut eval(const dp::SkipIn& in);
  std::vector<dp::SkipOut> eval_batch(std::span<const dp::SkipIn> in);
};

class RtlSampleAddress : public RtlChannel {  // leapcast_sample_addr
 public:
  RtlSampleAddress();
  dp::AddressOut eval(const dp::AddressIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::AddressOut> eval_batch(std::span<const dp::AddressIn> in,
                                         const dp::DatapathConfig& cfg = {});
};

class RtlTrilinear : public RtlChannel {  // leapcast_trilinear
 public:
  RtlTrilinear();
  dp::TrilinearOut eval(const dp::TrilinearIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::TrilinearOut> eval_batch(std::span<const dp::TrilinearIn> in,
                                           const dp::DatapathConfig& cfg = {});
};

class RtlGradientCentral : public RtlChannel {  // leapcast_gradient, mode 0
 public:
  RtlGradientCentral();
  dp::Grad3 eval(const dp::GradCentralIn& in);
  std::vector<dp::Grad3> eval_batch(std::span<const dp::GradCentralIn> in);
};

class RtlGradientCell : public RtlChannel {  // leapcast_gradient, mode 1
 public:
  RtlGradientCell();
  dp::Grad3 eval(const dp::GradCellIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::Grad3> eval_batch(std::span<const dp::GradCellIn> in,
                                    const dp::DatapathConfig& cfg = {});
};

class RtlLutIndex : public RtlChannel {  // leapcast_classifier, index channel
 public:
  RtlLutIndex();
  uint16_t eval(uint32_t value, const dp::DatapathConfig& cfg = {});
  std::vector<uint16_t> eval_batch(std::span<const uint32_t> values,
                                   const dp::DatapathConfig& cfg = {});
};

class RtlClassify : public RtlChannel {  // leapcast_classifier, classify channel
 public:
  RtlClassify();
  dp::ClassifyOut eval(uint64_t lut_word, const dp::DatapathConfig& cfg = {});
  std::vector<dp::ClassifyOut> eval_batch(std::span<const uint64_t> lut_words,
                                          const dp::DatapathConfig& cfg = {});
};

class RtlShadeCosine : public RtlChannel {  // leapcast_shader, cosine channel
 public:
  RtlShadeCosine();
  dp::ShadeCosOut eval(const dp::ShadeCosIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::ShadeCosOut> eval_batch(std::span<const dp::ShadeCosIn> in,
                                          const dp::DatapathConfig& cfg = {});
};

class RtlShade : public RtlChannel {  // leapcast_shader, shade channel
 public:
  RtlShade();
  dp::Rgba eval(const dp::ShadeIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::Rgba> eval_batch(std::span<const dp::ShadeIn> in,
                                   const dp::DatapathConfig& cfg = {});
};

class RtlComposite : public RtlChannel {  // leapcast_compositor, composite channel
 public:
  RtlComposite();
  dp::CompositeOut eval(const dp::CompositeIn& in, const dp::DatapathConfig& cfg = {});
  std::vector<dp::CompositeOut> eval_batch(std::span<const dp::CompositeIn> in,
                                           const dp::DatapathConfig& cfg = {});
};

class RtlPixel : public RtlChannel {  // leapcast_compositor, pixel channel
 public:
  RtlPixel();
  std::array<uint8_t, 4> eval(const dp::Acc& acc, const dp::DatapathConfig& cfg = {});
  std::vector<std::array<uint8_t, 4>> eval_batch(std::span<const dp::Acc> acc,
                                                 const dp::DatapathConfig& cfg = {});
};

}  // namespace leapcast::rtl
