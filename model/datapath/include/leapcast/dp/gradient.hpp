// Gradient unit. Both methods return g_a ~ s(p + e_a) - s(p - e_a) in value units (Q.VF, signed),
// that is twice the index-space derivative; the shading unit applies the spacing.
#pragma once

#include <array>
#include <cstdint>

#include "leapcast/dp/config.hpp"

namespace leapcast::dp {

using Grad3 = std::array<int32_t, 3>;

// Central differences of the interpolated values at the six neighbours p +- e_a.
struct GradCentralIn {
  std::array<uint32_t, 3> plus{0, 0, 0};   // s(p + e_a), Q12.VF
  std::array<uint32_t, 3> minus{0, 0, 0};  // s(p - e_a)
};
Grad3 gradient_central(const GradCentralIn& in);

// Analytic derivative of the trilinear cell: g_x = 2 * sum over (y, z) corner weights of
// (c(1,y,z) - c(0,y,z)), rounded to VF bits half away from zero (so g(-f) = -g(f)).
struct GradCellIn {
  std::array<uint16_t, 8> corners{};
  std::array<uint16_t, 3> w{0, 0, 0};
};
Grad3 gradient_cell(const GradCellIn& in, const DatapathConfig& cfg);

}  // namespace leapcast::dp
