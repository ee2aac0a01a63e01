#include "leapcast/transfer_function.hpp"

#include <algorithm>
#include <cmath>

#include "leapcast/volume.hpp"

namespace leapcast {

TransferFunction::TransferFunction(std::vector<TfPoint> points, std::string name)
    : points_(std::move(points)), name_(std::move(name)) {
  validate();
}

void TransferFunction::validate() const {
  if (points_.empty()) throw InputError("transfer function '" + name_ + "': no control points");
  for (size_t i = 0; i < points_.size(); ++i) {
    const TfPoint& p = points_[i];
    const std::string where = "transfer function '" + name_ + "' point " + std::to_string(i);
    for (double v : {p.hu, p.r, p.g, p.b, p.alpha}) {
      if (!std::isfinite(v)) throw InputError(where + ": value is not finite");
    }
    for (double v : {p.r, p.g, p.b, p.alpha}) {
      if (v < 0.0 || v > 1.0) throw InputError(where + ": colour and alpha must be in [0, 1]");
    }
    if (i > 0 && !(p.hu > points_[i - 1].hu)) {
      throw InputError(where + ": hu must increase strictly from point to point");
    }
  }
}

TfPoint TransferFunction::evaluate(double hu) const {
  if (hu <= points_.front().hu) return points_.front();
  if (hu >= points_.back().hu) return points_.back();
  auto hi = std::upper_bound(points_.begin(), points_.end(), hu,
                             [](double h, const TfPoint& p) { return h < p.hu; });
  const TfPoint& b = *hi;
  const TfPoint& a = *(hi - 1);
  const double t = (hu - a.hu) / (b.hu - a.hu);
  auto mix = [t](double x, double y) { return x + (y - x) * t; };
  return {hu, mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b), mix(a.alpha, b.alpha)};
}

std::vector<std::array<float, 4>> TransferFunction::bake(double step_mm) const {
  std::vector<std::array<float, 4>> lut(4096);
  for (int v = 0; v < 4096; ++v) {
    const TfPoint p = evaluate(double(v + Volume::kMinHu));
    double a = p.alpha;
    if (a > 0.0 && a < 1.0) a = 1.0 - std::pow(1.0 - a, step_mm);
    lut[v] = {float(p.r), float(p.g), float(p.b), float(a)};
  }
  return lut;
}

int TransferFunction::transparent_up_to() const {
  for (int hu = Volume::kMinHu; hu <= Volume::kMaxHu; ++hu) {
    if (evaluate(double(hu)).alpha > 0.0) return hu - 1;
  }
  return Volume::kMaxHu;
}

TransferFunction transfer_function_preset(const std::string& name) {
  if (name == "wall") {
    // Opaque mucosa: transparent air, a steep ramp over the air/tissue partial-volume band.
    return TransferFunction({{-600, 0.85, 0.45, 0.38, 0.0},
                             {-350, 0.92, 0.62, 0.52, 0.9},
                             {200, 0.95, 0.75, 0.65, 1.0},
                             {3071, 1.0, 1.0, 1.0, 1.0}},
                            name);
  }
  if (name == "biopsy") {
    // Electronic biopsy: the first millimetres of wall are faint, so structures behind it
    // (denser tissue, tagged fluid, bone) show through in their own colours.
    return TransferFunction({{-600, 0.9, 0.5, 0.45, 0.0},
                             {-300, 0.9, 0.55, 0.5, 0.04},
                             {40, 0.8, 0.45, 0.45, 0.06},
                             {120, 0.95, 0.3, 0.25, 0.5},
                             {300, 1.0, 0.95, 0.6, 0.9},
                             {3071, 1.0, 1.0, 1.0, 1.0}},
                            name);
  }
  if (name == "bone") {
    return TransferFunction(
        {{150, 0.9, 0.85, 0.7, 0.0}, {400, 1.0, 0.97, 0.9, 0.8}, {3071, 1.0, 1.0, 1.0, 1.0}}, name);
  }
  if (name == "air-opaque") {
    // Deliberately wrong for endoscopy: air is visible, so no empty space exists to leap.
    return TransferFunction({{-1024, 0.2, 0.4, 0.9, 0.05}, {3071, 0.2, 0.4, 0.9, 0.05}}, name);
  }
  std::string valid;
  for (const auto& n : transfer_function_preset_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw InputError("unknown transfer function preset '" + name + "' (valid: " + valid + ")");
}

std::vector<std::string> transfer_function_preset_names() {
  return {"wall", "biopsy", "bone", "air-opaque"};
}

}  // namespace leapcast
