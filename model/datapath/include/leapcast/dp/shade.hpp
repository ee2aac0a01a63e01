// Shading unit: headlight along the ray, none / diffuse / Phong with a specular power LUT.
#pragma once

#include <array>
#include <cstdint>

#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/config.hpp"
#include "leapcast/dp/frame.hpp"
#include "leapcast/dp/gradient.hpp"

namespace leapcast::dp {

// Stage 1: c = |N.L| in Q.16. gw_a = trunc(g_a * grad_scale_a / 2^(8+VF)) (world gradient in
// 2^-8 value units, |gw_a| < 2^21); dot = sum gw_a * light_a; n = isqrt(sum gw_a^2 << 16);
// c = min(2^16, (|dot| << 8) / n), and c = 2^16 when n == 0 (lit as if facing the light).
// The specular LUT is read at spec_index and spec_index + 1 (clamped to 2^10).
struct ShadeCosIn {
  Grad3 g{0, 0, 0};
  Vec3u32 grad_scale{0, 0, 0};  // Q1.16
  Vec3i32 light{0, 0, 0};       // Q1.16
};
struct ShadeCosOut {
  uint32_t cos = 0;         // Q.16, [0, 65536]
  uint16_t spec_index = 0;  // cos >> 6, [0, 1024]
  uint8_t spec_frac = 0;    // cos & 63
};
ShadeCosOut shade_cosine(const ShadeCosIn& in, const DatapathConfig& cfg);

// Stage 2: colour = rgb * (ka + kd*c) [+ ks * spec] per channel, clamped to 2^AF - 1; alpha
// passes through. spec = spec_lo + (spec_hi - spec_lo) * spec_frac / 64, entries Q.16 of c^n.
struct ShadeIn {
  ShadeMode mode = ShadeMode::kNone;
  Rgba rgba;
  uint32_t cos = 0;
  uint32_t spec_lo = 0, spec_hi = 0;
  uint8_t spec_frac = 0;
  uint32_t ka = 0, kd = 0, ks = 0;  // Q4.12
};
Rgba shade(const ShadeIn& in, const DatapathConfig& cfg);

// The specular LUT for a shininess: entry j = round((j / 2^10)^shininess * 2^16), 2^10 + 1 words.
std::array<uint32_t, (1u << hw::kSpecLutLog2) + 1> make_spec_lut(double shininess);

}  // namespace leapcast::dp
