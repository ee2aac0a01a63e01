#include "leapcast/rtl/units.hpp"

#include <stdexcept>

#include "Vleapcast_classifier.h"
#include "Vleapcast_classifier_leapcast_classifier.h"
#include "Vleapcast_compositor.h"
#include "Vleapcast_compositor_leapcast_compositor.h"
#include "Vleapcast_gradient.h"
#include "Vleapcast_gradient_leapcast_gradient.h"
#include "Vleapcast_sample_addr.h"
#include "Vleapcast_sample_addr_leapcast_sample_addr.h"
#include "Vleapcast_shader.h"
#include "Vleapcast_shader_leapcast_shader.h"
#include "Vleapcast_skip_unit.h"
#include "Vleapcast_skip_unit_leapcast_skip_unit.h"
#include "Vleapcast_trilinear.h"
#include "Vleapcast_trilinear_leapcast_trilinear.h"
#include "channel.hpp"
#include "leapcast/vl/ports.hpp"

namespace leapcast::rtl {

using detail::ModelChannel;
using vl::get;
using vl::get_el;
using vl::put_el;
using vl::sign_extend;

namespace {

constexpr int kW = hw::kWeightBits;
constexpr int kDimBits = hw::kDimBits;
constexpr int kIntBits = hw::kPosWordBits - hw::kPosFracBits;
constexpr int kAccBits = hw::kAccFracBits + 1;
constexpr int kChanBits = hw::kAccFracBits;
constexpr int kCosBits = hw::kShadeFracBits + 1;
constexpr int kScaleBits = hw::kGradScaleFracBits + 1;
constexpr int kLightBits = hw::kLightFracBits + 2;
constexpr int kGwBits = 22;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("rtl bridge: ") + what);
}
void require_default(const dp::DatapathConfig& cfg) {
  require(cfg == dp::DatapathConfig{}, "the RTL is built for the default datapath widths only");
}
void require_dims(const dp::Vec3i32& dims) {
  for (int32_t d : dims) require(d >= 0 && d < (1 << kDimBits), "dims outside [0, 2^dim_bits)");
}
bool fits_unsigned(uint64_t v, int bits) {
  return v < (uint64_t(1) << bits);
}
bool fits_signed(int64_t v, int bits) {
  return v >= -(int64_t(1) << (bits - 1)) && v < (int64_t(1) << (bits - 1));
}

template <class M>
ModelChannel<M>& as(std::unique_ptr<detail::Channel>& ch) {
  return static_cast<ModelChannel<M>&>(*ch);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
RtlChannel::RtlChannel(std::unique_ptr<detail::Channel> ch) : ch_(std::move(ch)) {}
RtlChannel::RtlChannel(RtlChannel&&) noexcept = default;
RtlChannel& RtlChannel::operator=(RtlChannel&&) noexcept = default;
RtlChannel::~RtlChannel() = default;
uint64_t RtlChannel::cycles() const {
  return ch_->cycles();
}
uint64_t RtlChannel::transactions() const {
  return ch_->transactions();
}
int RtlChannel::latency() const {
  return ch_->latency();
}
void RtlChannel::enable_trace(const std::string& path) {
  ch_->enable_trace(path);
}

// ------------------------------------------------------------------------------------------------
using VSkip = Vleapcast_skip_unit;
using SkipUnit = Vleapcast_skip_unit_leapcast_skip_unit;

RtlSkipAddress::RtlSkipAddress()
    : RtlChannel(std::make_unique<ModelChannel<VSkip>>(SkipUnit::ADDR_LATENCY)) {}

std::vector<dp::SkipAddressOut> RtlSkipAddress::eval_batch(std::span<const dp::SkipAddressIn> in,
                                                           const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) require_dims(x.dims);
  return as<VSkip>(ch_).run<dp::SkipAddressOut>(
      in,
      [](VSkip& m, const dp::SkipAddressIn& x) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.pos_i, a, 32, uint32_t(x.pos[a]));
          put_el(m.dims_i, a, kDimBits, uint32_t(x.dims[a]));
        }
      },
      [](VSkip& m, bool v) { m.addr_valid_i = v; }, [](VSkip& m) { return m.addr_valid_o != 0; },
      [](VSkip& m) {
        dp::SkipAddressOut o;
        o.inside = m.inside_o != 0;
        o.bank = m.bank_o;
        o.addr = m.addr_o;
        return o;
      });
}
dp::SkipAddressOut RtlSkipAddress::eval(const dp::SkipAddressIn& in,
                                        const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

RtlSkip::RtlSkip() : RtlChannel(std::make_unique<ModelChannel<VSkip>>(SkipUnit::LATENCY)) {}

std::vector<dp::SkipOut> RtlSkip::eval_batch(std::span<const dp::SkipIn> in) {
  for (const auto& x : in) require(uint8_t(x.mode) <= 3, "leap mode is a 2-bit field");
  return as<VSkip>(ch_).run<dp::SkipOut>(
      in,
      [](VSkip& m, const dp::SkipIn& x) {
        m.mode_i = uint8_t(x.mode);
        m.ds_valid_i = x.ds_valid;
        m.ds_i = x.ds;
        m.margin_i = x.margin;
        m.inv_step_i = x.inv_step;
      },
      [](VSkip& m, bool v) { m.valid_i = v; }, [](VSkip& m) { return m.valid_o != 0; },
      [](VSkip& m) { return dp::SkipOut{m.advance_o}; });
}
dp::SkipOut RtlSkip::eval(const dp::SkipIn& in) {
  return eval_batch({&in, 1}).front();
}

// ------------------------------------------------------------------------------------------------
using VAddr = Vleapcast_sample_addr;

RtlSampleAddress::RtlSampleAddress()
    : RtlChannel(std::make_unique<ModelChannel<VAddr>>(
          Vleapcast_sample_addr_leapcast_sample_addr::LATENCY)) {}

std::vector<dp::AddressOut> RtlSampleAddress::eval_batch(std::span<const dp::AddressIn> in,
                                                         const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) require_dims(x.dims);
  return as<VAddr>(ch_).run<dp::AddressOut>(
      in,
      [](VAddr& m, const dp::AddressIn& x) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.pos_i, a, 32, uint32_t(x.pos[a]));
          put_el(m.dims_i, a, kDimBits, uint32_t(x.dims[a]));
        }
      },
      [](VAddr& m, bool v) { m.valid_i = v; }, [](VAddr& m) { return m.valid_o != 0; },
      [](VAddr& m) {
        dp::AddressOut o;
        for (int a = 0; a < 3; ++a) {
          o.base[a] = int32_t(sign_extend(get_el(m.base_o, a, kIntBits), kIntBits));
          o.w[a] = uint16_t(get_el(m.w_o, a, kW));
        }
        o.parity = m.parity_o;
        for (int b = 0; b < 8; ++b) {
          o.bank_addr[b] = uint32_t(get_el(m.bank_addr_o, b, 32));
          o.bank_valid[b] = ((m.bank_valid_o >> b) & 1) != 0;
        }
        return o;
      });
}
dp::AddressOut RtlSampleAddress::eval(const dp::AddressIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

// ------------------------------------------------------------------------------------------------
using VTri = Vleapcast_trilinear;

RtlTrilinear::RtlTrilinear()
    : RtlChannel(
          std::make_unique<ModelChannel<VTri>>(Vleapcast_trilinear_leapcast_trilinear::LATENCY)) {}

std::vector<dp::TrilinearOut> RtlTrilinear::eval_batch(std::span<const dp::TrilinearIn> in,
                                                       const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) {
    for (uint16_t w : x.w) require(fits_unsigned(w, kW), "weight wider than weight_bits");
    require(x.out_frac_bits >= 0 && x.out_frac_bits <= 3 * kW,
            "out_frac_bits outside [0, 3 * weight_bits]");
  }
  return as<VTri>(ch_).run<dp::TrilinearOut>(
      in,
      [](VTri& m, const dp::TrilinearIn& x) {
        for (int c = 0; c < 8; ++c) put_el(m.corners_i, c, 16, x.corners[c]);
        for (int a = 0; a < 3; ++a) put_el(m.w_i, a, kW, x.w[a]);
        m.out_frac_bits_i = uint8_t(x.out_frac_bits);
      },
      [](VTri& m, bool v) { m.valid_i = v; }, [](VTri& m) { return m.valid_o != 0; },
      [](VTri& m) { return dp::TrilinearOut{m.value_o}; });
}
dp::TrilinearOut RtlTrilinear::eval(const dp::TrilinearIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

// ------------------------------------------------------------------------------------------------
using VGrad = Vleapcast_gradient;
constexpr int kGradLatency = Vleapcast_gradient_leapcast_gradient::LATENCY;

dp::Grad3 read_grad(VGrad& m) {
  return {int32_t(get_el(m.g_o, 0, 32)), int32_t(get_el(m.g_o, 1, 32)),
          int32_t(get_el(m.g_o, 2, 32))};
}

RtlGradientCentral::RtlGradientCentral()
    : RtlChannel(std::make_unique<ModelChannel<VGrad>>(kGradLatency)) {}

std::vector<dp::Grad3> RtlGradientCentral::eval_batch(std::span<const dp::GradCentralIn> in) {
  return as<VGrad>(ch_).run<dp::Grad3>(
      in,
      [](VGrad& m, const dp::GradCentralIn& x) {
        m.mode_i = 0;
        for (int a = 0; a < 3; ++a) {
          put_el(m.plus_i, a, 32, x.plus[a]);
          put_el(m.minus_i, a, 32, x.minus[a]);
        }
      },
      [](VGrad& m, bool v) { m.valid_i = v; }, [](VGrad& m) { return m.valid_o != 0; }, read_grad);
}
dp::Grad3 RtlGradientCentral::eval(const dp::GradCentralIn& in) {
  return eval_batch({&in, 1}).front();
}

RtlGradientCell::RtlGradientCell()
    : RtlChannel(std::make_unique<ModelChannel<VGrad>>(kGradLatency)) {}

std::vector<dp::Grad3> RtlGradientCell::eval_batch(std::span<const dp::GradCellIn> in,
                                                   const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) {
    for (uint16_t w : x.w) require(fits_unsigned(w, kW), "weight wider than weight_bits");
  }
  return as<VGrad>(ch_).run<dp::Grad3>(
      in,
      [](VGrad& m, const dp::GradCellIn& x) {
        m.mode_i = 1;
        for (int c = 0; c < 8; ++c) put_el(m.corners_i, c, 16, x.corners[c]);
        for (int a = 0; a < 3; ++a) put_el(m.w_i, a, kW, x.w[a]);
      },
      [](VGrad& m, bool v) { m.valid_i = v; }, [](VGrad& m) { return m.valid_o != 0; }, read_grad);
}
dp::Grad3 RtlGradientCell::eval(const dp::GradCellIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

// ------------------------------------------------------------------------------------------------
using VCls = Vleapcast_classifier;
using ClsUnit = Vleapcast_classifier_leapcast_classifier;

RtlLutIndex::RtlLutIndex()
    : RtlChannel(std::make_unique<ModelChannel<VCls>>(ClsUnit::IDX_LATENCY)) {}

std::vector<uint16_t> RtlLutIndex::eval_batch(std::span<const uint32_t> values,
                                              const dp::DatapathConfig& cfg) {
  require_default(cfg);
  return as<VCls>(ch_).run<uint16_t>(
      values, [](VCls& m, uint32_t v) { m.value_i = v; },
      [](VCls& m, bool v) { m.idx_valid_i = v; }, [](VCls& m) { return m.idx_valid_o != 0; },
      [](VCls& m) { return uint16_t(m.lut_index_o); });
}
uint16_t RtlLutIndex::eval(uint32_t value, const dp::DatapathConfig& cfg) {
  return eval_batch({&value, 1}, cfg).front();
}

RtlClassify::RtlClassify() : RtlChannel(std::make_unique<ModelChannel<VCls>>(ClsUnit::LATENCY)) {}

std::vector<dp::ClassifyOut> RtlClassify::eval_batch(std::span<const uint64_t> lut_words,
                                                     const dp::DatapathConfig& cfg) {
  require_default(cfg);
  return as<VCls>(ch_).run<dp::ClassifyOut>(
      lut_words, [](VCls& m, uint64_t w) { m.lut_word_i = w; },
      [](VCls& m, bool v) { m.valid_i = v; }, [](VCls& m) { return m.valid_o != 0; },
      [](VCls& m) {
        dp::ClassifyOut o;
        o.rgba = {
            uint32_t(get_el(m.rgba_o, 0, kChanBits)), uint32_t(get_el(m.rgba_o, 1, kChanBits)),
            uint32_t(get_el(m.rgba_o, 2, kChanBits)), uint32_t(get_el(m.rgba_o, 3, kChanBits))};
        o.transparent = m.transparent_o != 0;
        return o;
      });
}
dp::ClassifyOut RtlClassify::eval(uint64_t lut_word, const dp::DatapathConfig& cfg) {
  return eval_batch({&lut_word, 1}, cfg).front();
}

// ------------------------------------------------------------------------------------------------
using VShade = Vleapcast_shader;
using ShadeUnit = Vleapcast_shader_leapcast_shader;

RtlShadeCosine::RtlShadeCosine()
    : RtlChannel(std::make_unique<ModelChannel<VShade>>(ShadeUnit::COS_LATENCY)) {}

std::vector<dp::ShadeCosOut> RtlShadeCosine::eval_batch(std::span<const dp::ShadeCosIn> in,
                                                        const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) {
    for (int a = 0; a < 3; ++a) {
      require(fits_unsigned(x.grad_scale[a], kScaleBits), "grad_scale above 2^17 - 1");
      require(fits_signed(x.light[a], kLightBits), "light outside signed 18 bits");
      const int64_t p = int64_t(x.g[a]) * int64_t(x.grad_scale[a]);
      const int64_t gw =
          p < 0 ? -((-p) >> (8 + hw::kValueFracBits)) : p >> (8 + hw::kValueFracBits);
      require(fits_signed(gw, kGwBits) && gw != -(int64_t(1) << (kGwBits - 1)),
              "|g * grad_scale| / 2^16 must be below 2^21");
    }
  }
  return as<VShade>(ch_).run<dp::ShadeCosOut>(
      in,
      [](VShade& m, const dp::ShadeCosIn& x) {
        for (int a = 0; a < 3; ++a) {
          put_el(m.g_i, a, 32, uint32_t(x.g[a]));
          put_el(m.grad_scale_i, a, kScaleBits, x.grad_scale[a]);
          put_el(m.light_i, a, kLightBits, uint32_t(x.light[a]));
        }
      },
      [](VShade& m, bool v) { m.cos_valid_i = v; }, [](VShade& m) { return m.cos_valid_o != 0; },
      [](VShade& m) {
        dp::ShadeCosOut o;
        o.cos = m.cos_o;
        o.spec_index = m.spec_index_o;
        o.spec_frac = m.spec_frac_o;
        return o;
      });
}
dp::ShadeCosOut RtlShadeCosine::eval(const dp::ShadeCosIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

RtlShade::RtlShade() : RtlChannel(std::make_unique<ModelChannel<VShade>>(ShadeUnit::LATENCY)) {}

std::vector<dp::Rgba> RtlShade::eval_batch(std::span<const dp::ShadeIn> in,
                                           const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : in) {
    require(uint8_t(x.mode) <= 3, "shade mode is a 2-bit field");
    for (uint32_t c : {x.rgba.r, x.rgba.g, x.rgba.b, x.rgba.a}) {
      require(fits_unsigned(c, kChanBits), "colour channel above 2^AF - 1");
    }
    require(fits_unsigned(x.cos, kCosBits) && fits_unsigned(x.spec_lo, kCosBits) &&
                fits_unsigned(x.spec_hi, kCosBits),
            "cos or specular entry above 2^17 - 1");
    require(fits_unsigned(x.spec_frac, hw::kShadeFracBits - hw::kSpecLutLog2),
            "spec_frac above 63");
    require(fits_unsigned(x.ka, hw::kLightCoefBits) && fits_unsigned(x.kd, hw::kLightCoefBits) &&
                fits_unsigned(x.ks, hw::kLightCoefBits),
            "ka, kd or ks wider than light_coef_bits");
  }
  return as<VShade>(ch_).run<dp::Rgba>(
      in,
      [](VShade& m, const dp::ShadeIn& x) {
        m.mode_i = uint8_t(x.mode);
        put_el(m.rgba_i, 0, kChanBits, x.rgba.r);
        put_el(m.rgba_i, 1, kChanBits, x.rgba.g);
        put_el(m.rgba_i, 2, kChanBits, x.rgba.b);
        put_el(m.rgba_i, 3, kChanBits, x.rgba.a);
        m.cos_i = x.cos;
        m.spec_lo_i = x.spec_lo;
        m.spec_hi_i = x.spec_hi;
        m.spec_frac_i = x.spec_frac;
        m.ka_i = uint16_t(x.ka);
        m.kd_i = uint16_t(x.kd);
        m.ks_i = uint16_t(x.ks);
      },
      [](VShade& m, bool v) { m.valid_i = v; }, [](VShade& m) { return m.valid_o != 0; },
      [](VShade& m) {
        return dp::Rgba{
            uint32_t(get_el(m.rgba_o, 0, kChanBits)), uint32_t(get_el(m.rgba_o, 1, kChanBits)),
            uint32_t(get_el(m.rgba_o, 2, kChanBits)), uint32_t(get_el(m.rgba_o, 3, kChanBits))};
      });
}
dp::Rgba RtlShade::eval(const dp::ShadeIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

// ------------------------------------------------------------------------------------------------
using VComp = Vleapcast_compositor;
using CompUnit = Vleapcast_compositor_leapcast_compositor;

dp::Acc read_acc(VComp& m) {
  return {uint32_t(get_el(m.acc_o, 0, kAccBits)), uint32_t(get_el(m.acc_o, 1, kAccBits)),
          uint32_t(get_el(m.acc_o, 2, kAccBits)), uint32_t(get_el(m.acc_o, 3, kAccBits))};
}

RtlComposite::RtlComposite()
    : RtlChannel(std::make_unique<ModelChannel<VComp>>(CompUnit::LATENCY)) {}

std::vector<dp::CompositeOut> RtlComposite::eval_batch(std::span<const dp::CompositeIn> in,
                                                       const dp::DatapathConfig& cfg) {
  require_default(cfg);
  constexpr uint32_t kOne = 1u << hw::kAccFracBits;
  for (const auto& x : in) {
    require(x.acc.a <= kOne && x.acc.r <= x.acc.a && x.acc.g <= x.acc.a && x.acc.b <= x.acc.a,
            "accumulator breaks r, g, b <= a <= 2^AF");
    for (uint32_t c : {x.sample.r, x.sample.g, x.sample.b, x.sample.a}) {
      require(fits_unsigned(c, kChanBits), "sample channel above 2^AF - 1");
    }
    require(fits_unsigned(x.ert_threshold, kAccBits), "ert_threshold above 2^(AF+1) - 1");
  }
  return as<VComp>(ch_).run<dp::CompositeOut>(
      in,
      [](VComp& m, const dp::CompositeIn& x) {
        const uint32_t acc[4] = {x.acc.r, x.acc.g, x.acc.b, x.acc.a};
        const uint32_t s[4] = {x.sample.r, x.sample.g, x.sample.b, x.sample.a};
        for (int ch = 0; ch < 4; ++ch) {
          put_el(m.acc_i, ch, kAccBits, acc[ch]);
          put_el(m.sample_i, ch, kChanBits, s[ch]);
        }
        m.ert_i = x.ert;
        m.ert_threshold_i = x.ert_threshold;
      },
      [](VComp& m, bool v) { m.valid_i = v; }, [](VComp& m) { return m.valid_o != 0; },
      [](VComp& m) {
        return dp::CompositeOut{read_acc(m), m.terminate_o != 0};
      });
}
dp::CompositeOut RtlComposite::eval(const dp::CompositeIn& in, const dp::DatapathConfig& cfg) {
  return eval_batch({&in, 1}, cfg).front();
}

RtlPixel::RtlPixel() : RtlChannel(std::make_unique<ModelChannel<VComp>>(CompUnit::PIXEL_LAT)) {}

std::vector<std::array<uint8_t, 4>> RtlPixel::eval_batch(std::span<const dp::Acc> acc,
                                                         const dp::DatapathConfig& cfg) {
  require_default(cfg);
  for (const auto& x : acc) {
    for (uint32_t c : {x.r, x.g, x.b, x.a}) {
      require(fits_unsigned(c, kAccBits), "accumulator channel above 2^(AF+1) - 1");
    }
  }
  return as<VComp>(ch_).run<std::array<uint8_t, 4>>(
      acc,
      [](VComp& m, const dp::Acc& x) {
        const uint32_t v[4] = {x.r, x.g, x.b, x.a};
        for (int ch = 0; ch < 4; ++ch) put_el(m.pix_acc_i, ch, kAccBits, v[ch]);
      },
      [](VComp& m, bool v) { m.pix_valid_i = v; }, [](VComp& m) { return m.pix_valid_o != 0; },
      [](VComp& m) {
        std::array<uint8_t, 4> p{};
        for (int ch = 0; ch < 4; ++ch) p[ch] = uint8_t(get_el(m.pixel_o, ch, 8));
        return p;
      });
}
std::array<uint8_t, 4> RtlPixel::eval(const dp::Acc& acc, const dp::DatapathConfig& cfg) {
  return eval_batch({&acc, 1}, cfg).front();
}

}  // namespace leapcast::rtl
