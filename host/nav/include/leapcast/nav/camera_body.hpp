// The navigation camera as a rigid body pushed through the potential field.
#pragma once

#include <glm/glm.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/nav/potential_field.hpp"

namespace leapcast::nav {

// Units: mm, s, and a unit mass scale. See docs/navigation.md for the equations.
struct BodyParams {
  double mass = 1.0;
  double damping = 3.0;            // linear drag coefficient c: F_drag = -c v
  double target_force = 20.0;      // |F_target| along -grad Dt (mm/s^2 per unit mass)
  double wall_force = 200.0;       // peak wall repulsion along +grad Ds
  double wall_influence_mm = 2.0;  // repulsion acts within this distance beyond the clearance
  double user_force = 60.0;        // scale of the user's steering input
  double clearance_mm = 1.5;       // hard limit: trilinear Ds never below this
  double max_speed_mm_s = 40.0;
  double inertia = 0.05;           // rotational inertia I
  double turn_stiffness = 1.0;     // torque k_r (f x f_desired)
  double angular_damping = 0.4;    // torque -c_w omega
  double roll_damping = 4.0;       // extra drag on the roll component of omega
  double follow_speed_mm_s = 0.5;  // below this speed the view holds still
};

struct BodyState {
  glm::dvec3 position{0.0};
  glm::dvec3 velocity{0.0};
  glm::dvec3 forward{0.0, 0.0, 1.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  glm::dvec3 omega{0.0};  // angular velocity, rad/s, world frame
};

class CameraBody {
 public:
  // Throws InputError if the start position is closer to the wall than the clearance.
  CameraBody(const PotentialField& field, const BodyParams& params, const BodyState& start);

  // Advances by dt seconds. steer is the user's input in the camera frame (x right, y up,
  // z forward), each component typically in [-1, 1]; use_target switches the pull to the target.
  void step(double dt, const glm::dvec3& steer, bool use_target = true);

  const BodyState& state() const { return s_; }
  BodyState& mutable_state() { return s_; }
  const BodyParams& params() const { return p_; }
  BodyParams& mutable_params() { return p_; }
  double clearance() const;  // trilinear Ds at the position
  Camera camera(double fov_y_deg = 90.0) const;
  // Times step() had to cancel motion toward the wall or reject a move.
  long constrained_steps() const { return constrained_; }

 private:
  glm::dvec3 safe_move(const glm::dvec3& from, glm::dvec3 d);
  const PotentialField& f_;
  BodyParams p_;
  BodyState s_;
  long constrained_ = 0;
};

}  // namespace leapcast::nav
