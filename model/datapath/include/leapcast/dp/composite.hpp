// Compositing unit: front to back, with early ray termination.
#pragma once

#include <array>
#include <cstdint>

#include "leapcast/dp/classify.hpp"
#include "leapcast/dp/config.hpp"

namespace leapcast::dp {

// Accumulated premultiplied colour and opacity, Q.AF. Invariants (proved in
// docs/architecture.md and tested): a <= 2^AF and r, g, b <= a.
using Acc = Rgba;

struct CompositeIn {
  Acc acc;
  Rgba sample;  // shaded colour and step opacity
  bool ert = false;
  uint32_t ert_threshold = 0;  // Q.AF
};
struct CompositeOut {
  Acc acc;
  bool terminate = false;  // ert && acc.a >= ert_threshold
};
// t = round((2^AF - A) * alpha / 2^AF); A += t; C += round(t * colour / 2^AF).
CompositeOut composite(const CompositeIn& in, const DatapathConfig& cfg);

// round(255 * x / 2^AF) per channel: the 8-bit premultiplied pixel.
std::array<uint8_t, 4> pixel_of(const Acc& acc, const DatapathConfig& cfg);

}  // namespace leapcast::dp
