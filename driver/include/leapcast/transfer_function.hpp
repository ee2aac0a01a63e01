// Transfer function: CT value to colour and opacity.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace leapcast {

struct TfPoint {
  double hu;
  double r, g, b;  // colour in [0, 1], not premultiplied
  double alpha;    // opacity per millimetre of travel, in [0, 1]
};

// Piecewise linear in HU between control points (sorted by hu); constant beyond the first and
// last point. Opacity is defined per 1 mm of ray; renderers correct it for their step.
class TransferFunction {
 public:
  TransferFunction() = default;
  explicit TransferFunction(std::vector<TfPoint> points, std::string name = "custom");

  const std::vector<TfPoint>& points() const { return points_; }
  const std::string& name() const { return name_; }

  // Colour and per-mm opacity at a CT value.
  TfPoint evaluate(double hu) const;

  // One table entry per 12-bit voxel value (HU + 1024, 0..4095): RGB and the opacity of one
  // sample of step_mm, alpha_step = 1 - (1 - alpha)^(step_mm / 1 mm). This table is what every
  // backend classifies with (the float backend interpolates between entries, the fixed-point
  // ones quantise it).
  std::vector<std::array<float, 4>> bake(double step_mm) const;

  // The highest HU h such that the table is exactly transparent for every value <= h, or
  // Volume::kMinHu - 1 if even the lowest value is visible. Leaping with a DistanceField is
  // lossless iff field.lumen_max_hu <= transparent_up_to().
  int transparent_up_to() const;

  // Throws InputError unless there is at least one point, every value is finite, colours and
  // opacities are in [0, 1], and hu is strictly increasing.
  void validate() const;

 private:
  std::vector<TfPoint> points_;
  std::string name_ = "custom";
};

// Named presets. "wall" (opaque pinkish mucosa, ramp from -600 HU), "biopsy" (translucent outer
// wall layers revealing denser tissue behind), "bone", "air-opaque" (a deliberately bad TF that
// makes air visible; leaping must switch off).
TransferFunction transfer_function_preset(const std::string& name);
std::vector<std::string> transfer_function_preset_names();

}  // namespace leapcast
