#include "leapcast/nav/flight_plan.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "leapcast/nav/centerline.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::nav {
namespace {

glm::dvec3 point_at(const std::vector<glm::dvec3>& p, const std::vector<double>& s, double at) {
  at = std::clamp(at, 0.0, s.back());
  const size_t i = size_t(std::upper_bound(s.begin(), s.end(), at) - s.begin());
  if (i >= p.size()) return p.back();
  const size_t a = i - 1;
  const double len = s[i] - s[a];
  return len > 0.0 ? p[a] + (at - s[a]) / len * (p[i] - p[a]) : p[a];
}

}  // namespace

std::vector<Camera> plan_flight(const std::vector<glm::dvec3>& path_mm, const FlightOptions& o) {
  if (o.frames < 1) throw InputError("flight: frames must be at least 1");
  std::vector<glm::dvec3> p = path_mm;
  if (o.reverse) std::reverse(p.begin(), p.end());
  std::vector<double> s{0.0};
  for (size_t i = 1; i < p.size(); ++i) s.push_back(s.back() + glm::length(p[i] - p[i - 1]));
  if (p.size() < 2 || !(s.back() > 0.0)) throw InputError("flight: the path has no length");

  const double total = s.back();
  std::vector<Camera> cams;
  glm::dvec3 up = o.initial_up;
  glm::dvec3 prev_f(0.0);
  for (int k = 0; k < o.frames; ++k) {
    // The last frame stops short of the end by the look-ahead so it still has a direction.
    const double span = std::max(0.0, total - std::min(o.look_ahead_mm, 0.5 * total));
    const double at = o.frames == 1 ? 0.0 : span * k / (o.frames - 1);
    const glm::dvec3 pos = point_at(p, s, at);
    glm::dvec3 f = point_at(p, s, at + std::min(o.look_ahead_mm, 0.5 * total)) - pos;
    f = glm::length(f) > 1e-9 ? glm::normalize(f) : (k ? prev_f : glm::dvec3(0, 0, 1));
    if (k == 0) {
      up = up - glm::dot(up, f) * f;
      if (glm::length(up) < 1e-6)
        up = std::fabs(f.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    } else {
      // Rotation-minimising transport: rotate up by the rotation taking the previous forward to f.
      const glm::dvec3 axis = glm::cross(prev_f, f);
      const double sn = glm::length(axis), cs = glm::dot(prev_f, f);
      if (sn > 1e-12) {
        const glm::dvec3 a = axis / sn;
        const double ang = std::atan2(sn, cs);
        up = up * std::cos(ang) + glm::cross(a, up) * std::sin(ang) +
             a * glm::dot(a, up) * (1.0 - std::cos(ang));
      }
    }
    up = glm::normalize(up - glm::dot(up, f) * f);
    prev_f = f;
    Camera c;
    c.position = pos;
    c.look_at = pos + f;
    c.up = up;
    c.fov_y_deg = o.fov_y_deg;
    cams.push_back(c);
  }
  return cams;
}

}  // namespace leapcast::nav
