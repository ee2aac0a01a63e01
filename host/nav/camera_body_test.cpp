#include "leapcast/nav/camera_body.hpp"

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "leapcast/nav/centerline.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"

namespace leapcast::nav {
namespace {

struct World {
  glm::dvec3 origin;
  std::shared_ptr<const DistanceField> ds;
  Centerline line;
  std::unique_ptr<PotentialField> field;
};

const World& colon() {
  static const World w = [] {
    prep::PhantomOptions po;
    po.kind = "colon";
    po.dims = {160, 160, 128};
    const prep::Phantom p = prep::make_phantom(po);
    World w;
    w.origin = p.volume.origin_mm;
    w.ds = std::make_shared<DistanceField>(prep::prepare(p.volume).field);
    CenterlineOptions co;
    co.min_clearance_mm = 2.0;
    w.line = extract_centerline(*w.ds, w.origin, co);
    w.field = std::make_unique<PotentialField>(w.ds, w.origin, w.line.points_mm.back());
    return w;
  }();
  return w;
}

BodyState start_of(const Centerline& c) {
  BodyState s;
  s.position = c.points_mm.front();
  s.forward = glm::normalize(c.points_mm[5] - c.points_mm[0]);
  s.up = std::fabs(s.forward.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  return s;
}

void expect_safe(const World& w, const CameraBody& body, int step) {
  const GridView& g = w.field->ds();
  const glm::dvec3 p = body.state().position;
  ASSERT_GE(g.sample(p), body.params().clearance_mm) << "step " << step;
  const glm::ivec3 v = g.nearest_voxel(p);
  ASSERT_TRUE(g.contains(v)) << "step " << step;
  ASSERT_GT(w.ds->at(v.x, v.y, v.z), 0.0f) << "left the lumen at step " << step;
}

TEST(CameraBody, HostileSteeringNeverBreaksTheClearance) {
  const World& w = colon();
  BodyParams bp;
  bp.clearance_mm = 2.0;
  CameraBody body(*w.field, bp, start_of(w.line));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  glm::dvec3 random_steer(0.0);
  double travelled = 0.0;
  const double dt = 1.0 / 30.0;
  for (int i = 0; i < 2400; ++i) {
    const BodyState& s = body.state();
    const glm::dvec3 right = glm::normalize(glm::cross(s.forward, s.up));
    // Straight at the nearest wall, three times the nominal input.
    const glm::dvec3 wall = -glm::normalize(w.field->ds().gradient(s.position));
    const glm::dvec3 at_wall =
        3.0 * glm::dvec3(glm::dot(wall, right), glm::dot(wall, s.up), glm::dot(wall, s.forward));
    glm::dvec3 steer;
    bool target = true;
    if (i < 600) {
      steer = at_wall;
    } else if (i < 1200) {
      if (i % 10 == 0) random_steer = {u(rng), u(rng), u(rng)};
      steer = random_steer;
    } else if (i < 1800) {
      steer = {0.0, 0.0, 3.0};  // full thrust ahead, into every bend
    } else {
      steer = at_wall;
      target = false;
    }
    const glm::dvec3 before = s.position;
    body.step(dt, steer, target);
    travelled += glm::length(body.state().position - before);
    expect_safe(w, body, i);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(body.constrained_steps(), 100);  // the wall was really pushed against
  EXPECT_GT(travelled, 50.0);                // and the camera was not simply frozen
}

TEST(CameraBody, TargetForcePullsAlongTheLumenAndViewFollowsMotion) {
  const World& w = colon();
  BodyParams bp;
  bp.clearance_mm = 2.0;
  CameraBody body(*w.field, bp, start_of(w.line));
  const double dt0 = w.field->dt_at(body.state().position);
  int aligned = 0, moving = 0;
  for (int i = 0; i < 1500; ++i) {
    body.step(1.0 / 30.0, glm::dvec3(0.0));
    expect_safe(w, body, i);
    if (HasFatalFailure()) return;
    const BodyState& s = body.state();
    if (i > 30 && glm::length(s.velocity) > 1.0) {
      ++moving;
      if (glm::dot(s.forward, glm::normalize(s.velocity)) > 0.7) ++aligned;  // within 45 degrees
    }
  }
  // It arrives: the whole lumen is travelled unsteered, and while moving the view looks where
  // it goes almost all the time (turns lag by the rotational inertia).
  EXPECT_LT(w.field->dt_at(body.state().position), 0.1 * dt0);
  ASSERT_GT(moving, 300);
  EXPECT_GT(aligned, 0.8 * moving);
  const BodyState& s = body.state();
  EXPECT_NEAR(glm::dot(s.forward, s.up), 0.0, 1e-9);
}

TEST(CameraBody, RollIsDampedFasterThanYaw) {
  const World& w = colon();
  BodyState st = start_of(w.line);
  BodyParams bp;
  bp.clearance_mm = 2.0;
  st.omega = 2.0 * st.forward;
  CameraBody roll(*w.field, bp, st);
  st.omega = 2.0 * st.up;
  CameraBody yaw(*w.field, bp, st);
  for (int i = 0; i < 5; ++i) {
    roll.step(1.0 / 30.0, glm::dvec3(0.0), false);
    yaw.step(1.0 / 30.0, glm::dvec3(0.0), false);
  }
  const double roll_rate = std::fabs(glm::dot(roll.state().omega, roll.state().forward));
  const double yaw_rate = std::fabs(glm::dot(yaw.state().omega, yaw.state().up));
  EXPECT_LT(roll_rate, 0.05);
  EXPECT_GT(yaw_rate, 4.0 * roll_rate);
}

TEST(CameraBody, StartTooCloseToTheWallIsRejected) {
  const World& w = colon();
  BodyParams bp;
  bp.clearance_mm = 1e6;
  EXPECT_THROW(CameraBody(*w.field, bp, start_of(w.line)), InputError);
}

}  // namespace
}  // namespace leapcast::nav
