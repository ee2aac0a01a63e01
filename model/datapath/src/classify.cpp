#include "leapcast/dp/classify.hpp"

#include "leapcast/dp/fixed.hpp"

namespace leapcast::dp {

uint64_t pack_lut_word(uint32_t r, uint32_t g, uint32_t b, uint32_t a) {
  constexpr uint64_t kLane = 0xFFFF;
  return (uint64_t(r) & kLane) | ((uint64_t(g) & kLane) << 16) | ((uint64_t(b) & kLane) << 32) |
         ((uint64_t(a) & kLane) << 48);
}

}  // namespace leapcast::dp
