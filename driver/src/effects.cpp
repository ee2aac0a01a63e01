#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "leapcast/lighting.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {

void shade_headlight(const glm::dvec3& g, const glm::dvec3& dir, const Lighting& light,
                     Shading shading, double rgb[3]) {
  if (shading == Shading::kNone) return;
  const double len = glm::length(g);
  const double c = len > 0.0 ? std::min(std::fabs(glm::dot(g, dir)) / len, 1.0) : 1.0;
  const double lit = light.ambient + light.diffuse * c;
  const double spec =
      shading == Shading::kPhong ? light.specular * std::pow(c, light.shininess) : 0.0;
  for (int k = 0; k < 3; ++k) rgb[k] = std::min(rgb[k] * lit + spec, 1.0);
}

void Lighting::validate() const {
  const struct {
    const char* name;
    double value, lo, hi;
  } fields[] = {{"ambient", ambient, 0.0, 1.0},
                {"diffuse", diffuse, 0.0, 1.0},
                {"specular", specular, 0.0, 1.0},
                {"shininess", shininess, 1.0, 256.0}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value) || f.value < f.lo || f.value > f.hi) {
      throw InputError(std::string("lighting.") + f.name + " must be in [" +
                       std::to_string(int(f.lo)) + ", " + std::to_string(int(f.hi)) + "], got " +
                       std::to_string(f.value));
    }
  }
}

void Effects::validate() const {
  if (!std::isfinite(step_mm) || step_mm < 0.01 || step_mm > 10.0) {
    throw InputError("effects: step_mm must be in [0.01, 10] mm, got " + std::to_string(step_mm));
  }
  if (!std::isfinite(early_termination) || early_termination <= 0.0 || early_termination > 1.0) {
    throw InputError("effects: early_termination must be in (0, 1], got " +
                     std::to_string(early_termination));
  }
  if (!std::isfinite(prefilter_mm) || prefilter_mm < 0.0 || prefilter_mm > 5.0) {
    throw InputError("effects: prefilter_mm must be in [0, 5] mm, got " +
                     std::to_string(prefilter_mm));
  }
  if (!(resample_mm == 0.0 || (resample_mm >= 0.1 && resample_mm <= 5.0))) {
    throw InputError("effects: resample_mm must be 0 (off) or in [0.1, 5] mm, got " +
                     std::to_string(resample_mm));
  }
}

std::string to_string(Shading s) {
  switch (s) {
    case Shading::kNone:
      return "none";
    case Shading::kDiffuse:
      return "diffuse";
    case Shading::kPhong:
      return "phong";
  }
  return "?";
}
std::string to_string(Gradient g) {
  switch (g) {
    case Gradient::kCentral:
      return "central";
    case Gradient::kCell:
      return "cell";
    case Gradient::kSobel:
      return "sobel";
  }
  return "?";
}
std::string to_string(LeapMode m) {
  switch (m) {
    case LeapMode::kPure:
      return "pure";
    case LeapMode::kLossless:
      return "leap";
    case LeapMode::kPaper:
      return "paper";
    case LeapMode::kZbuffer:
      return "zbuffer";
  }
  return "?";
}

Shading parse_shading(const std::string& s) {
  if (s == "none") return Shading::kNone;
  if (s == "diffuse") return Shading::kDiffuse;
  if (s == "phong") return Shading::kPhong;
  throw InputError("unknown shading '" + s + "' (valid: none, diffuse, phong)");
}
Gradient parse_gradient(const std::string& s) {
  if (s == "central") return Gradient::kCentral;
  if (s == "cell") return Gradient::kCell;
  if (s == "sobel") return Gradient::kSobel;
  throw InputError("unknown gradient '" + s + "' (valid: central, cell, sobel)");
}
LeapMode parse_leap_mode(const std::string& s) {
  if (s == "pure") return LeapMode::kPure;
  if (s == "leap") return LeapMode::kLossless;
  if (s == "paper") return LeapMode::kPaper;
  if (s == "zbuffer") return LeapMode::kZbuffer;
  throw InputError("unknown method '" + s + "' (valid: pure, leap, paper, zbuffer)");
}

}  // namespace leapcast
