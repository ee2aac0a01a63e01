#include "leapcast/nav/camera_body.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace leapcast::nav {
namespace {

glm::dvec3 unit_or(const glm::dvec3& v, const glm::dvec3& fallback) {
  const double l = glm::length(v);
  return l > 1e-12 ? v / l : fallback;
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

}  // namespace

CameraBody::CameraBody(const PotentialField& field, const BodyParams& params,
                       const BodyState& start)
    : f_(field), p_(params), s_(start) {
  s_.forward = unit_or(s_.forward, {0, 0, 1});
  s_.up = unit_or(s_.up - glm::dot(s_.up, s_.forward) * s_.forward, {0, 1, 0});
  if (clearance() < p_.clearance_mm) {
    throw InputError("camera: start position has " + std::to_string(clearance()) +
                     " mm clearance, less than the required " + std::to_string(p_.clearance_mm));
  }
}

double CameraBody::clearance() const {
  return f_.ds().sample(s_.position);
}

Camera CameraBody::camera(double fov_y_deg) const {
  Camera c;
  c.position = s_.position;
  c.look_at = s_.position + s_.forward;
  c.up = s_.up;
  c.fov_y_deg = fov_y_deg;
  return c;
}

// Moves from a position with clearance >= the limit so the end has it too. The move is cut to half
// the current Ds (a ball that holds no wall, so nothing is tunnelled through), its component toward
// the wall is cut to what the margin allows, and a final projection up grad Ds repairs the
// curvature error; a move that still fails is rejected, which keeps the invariant by construction.
glm::dvec3 CameraBody::safe_move(const glm::dvec3& from, glm::dvec3 d) {
  const GridView& ds = f_.ds();
  const double here = ds.sample(from);
  const double margin = here - p_.clearance_mm;
  const glm::dvec3 n = unit_or(ds.gradient(from), glm::dvec3(0.0));
  const double inward = -glm::dot(d, n);
  bool cut = false;
  if (inward > 0.5 * margin) {
    d += (inward - 0.5 * std::max(0.0, margin)) * n;
    cut = true;
  }
  const double len = glm::length(d);
  const double cap = 0.5 * here;
  if (len > cap) {
    d *= cap / len;
    cut = true;
  }
  glm::dvec3 to = from + d;
  for (int it = 0; it < 8 && ds.sample(to) < p_.clearance_mm; ++it) {
    const glm::dvec3 g = ds.gradient(to);
    const double gl = glm::length(g);
    if (gl < 1e-9) break;
    to += (p_.clearance_mm - ds.sample(to) + 1e-3) * g / (gl * gl);
    cut = true;
  }
  const glm::ivec3 v = ds.nearest_voxel(to);
  const bool inside = ds.contains(v) && ds.data[ds.index(v.x, v.y, v.z)] > 0.0f;
  if (!inside || ds.sample(to) < p_.clearance_mm || glm::length(to - from) > here) {
    ++constrained_;
    return from;
  }
  if (cut) ++constrained_;
  return to;
}

void CameraBody::step(double dt, const glm::dvec3& steer, bool use_target) {
  if (!(dt > 0.0)) return;
  const GridView& ds = f_.ds();
  const glm::dvec3 right = glm::normalize(glm::cross(s_.forward, s_.up));
  const glm::dvec3 user =
      p_.user_force * (steer.x * right + steer.y * s_.up + steer.z * s_.forward);

  glm::dvec3 force = user;
  const glm::dvec3 toward = use_target ? f_.toward_target(s_.position) : glm::dvec3(0.0);
  force += p_.target_force * toward;
  const double dsv = ds.sample(s_.position);
  const double w = std::clamp(1.0 - (dsv - p_.clearance_mm) / p_.wall_influence_mm, 0.0, 1.0);
  if (w > 0.0) {
    glm::dvec3 wall = p_.wall_force * w * w * unit_or(ds.gradient(s_.position), glm::dvec3(0.0));
    // In front of a fold grad Ds points back along the lumen and would balance the pull to the
    // target (a local minimum of the potential); only the part that does not oppose the pull acts.
    const double against = glm::dot(wall, toward);
    if (against < 0.0) wall -= against * toward;
    force += wall;
  }

  // Drag is integrated implicitly so any damping is stable at any frame time.
  s_.velocity = (s_.velocity + force / p_.mass * dt) / (1.0 + p_.damping / p_.mass * dt);
  const double speed = glm::length(s_.velocity);
  if (speed > p_.max_speed_mm_s) s_.velocity *= p_.max_speed_mm_s / speed;

  const glm::dvec3 from = s_.position;
  s_.position = safe_move(from, s_.velocity * dt);
  // Inelastic contact: whatever part of the intended move was refused is removed from the velocity.
  const glm::dvec3 actual = (s_.position - from) / dt;
  const glm::dvec3 n = unit_or(ds.gradient(s_.position), glm::dvec3(0.0));
  if (glm::dot(s_.velocity, n) < 0.0 && glm::length(actual - s_.velocity) > 1e-9) {
    s_.velocity -= glm::dot(s_.velocity, n) * n;
  }
  if (s_.position == from) s_.velocity = glm::dvec3(0.0);

  // The view turns toward the direction of motion through a damped rotational spring; the roll
  // component of the spin gets extra damping, so the horizon settles instead of spinning.
  glm::dvec3 torque(0.0);
  if (glm::length(actual) > p_.follow_speed_mm_s) {
    torque = p_.turn_stiffness * glm::cross(s_.forward, glm::normalize(actual));
  }
  s_.omega = (s_.omega + torque / p_.inertia * dt) / (1.0 + p_.angular_damping / p_.inertia * dt);
  const glm::dvec3 roll = glm::dot(s_.omega, s_.forward) * s_.forward;
  s_.omega -= roll * (1.0 - 1.0 / (1.0 + p_.roll_damping / p_.inertia * dt));
  const double rate = glm::length(s_.omega);
  if (rate > 1e-12) {
    const glm::dvec3 axis = s_.omega / rate;
    s_.forward = glm::normalize(rotate(s_.forward, axis, rate * dt));
    s_.up = rotate(s_.up, axis, rate * dt);
  }
  s_.up = glm::normalize(s_.up - glm::dot(s_.up, s_.forward) * s_.forward);
}

}  // namespace leapcast::nav
