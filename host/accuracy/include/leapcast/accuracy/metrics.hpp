// How far an image is from the ground truth.
#pragma once

#include <string>
#include <vector>

#include "leapcast/image.hpp"

namespace leapcast::accuracy {

struct ImageError {
  double psnr_db = 0.0;        // over RGB; +inf when identical
  int max_abs = 0;             // largest difference of any channel (RGBA), in 8-bit LSB
  double pct_over_1lsb = 0.0;  // % of pixels with some channel more than 1 LSB off
};

// Throws InputError when the sizes differ.
ImageError compare(const Image& truth, const Image& test);

// Indices of the points on the lower-left Pareto front of (cost, error): no other point is at
// most as costly and at most as wrong while being strictly better in one. Sorted by cost.
std::vector<size_t> pareto_front(const std::vector<double>& cost, const std::vector<double>& error);

}  // namespace leapcast::accuracy
