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

// Mean SSIM of the luminance (Y = 0.299 R + 0.587 G + 0.114 B, 8-bit), Gaussian window of
// sigma 1.5 px, C1 = (0.01 * 255)^2, C2 = (0.03 * 255)^2 (Wang et al. 2004); 1 when identical.
double ssim(const Image& truth, const Image& test);

// The ring-artefact measure (docs/accuracy.md): the RMS, in 8-bit luminance LSB, of the
// difference image test - truth band-passed to the rings' band, a difference of Gaussians with
// sigma 1 px and sigma 6 px: stair-step rings and fold moire are ripples a few pixels to a few
// tens of pixels wide, while per-pixel noise and smooth brightness offsets (early termination's
// missing light) fall outside the band.
double ring_rms(const Image& truth, const Image& test);

// |test - truth| of the luminance as a heat map (black 0, red, yellow, white at full_scale LSB
// and above), opaque.
Image error_map(const Image& truth, const Image& test, double full_scale = 32.0);

// Indices of the points on the lower-left Pareto front of (cost, error): no other point is at
// most as costly and at most as wrong while being strictly better in one. Sorted by cost.
std::vector<size_t> pareto_front(const std::vector<double>& cost, const std::vector<double>& error);

}  // namespace leapcast::accuracy
