// A small pipe phantom with polyps and its lumen field, for exact's tests and benchmark
// (the real phantoms come from host/prep, which driver/ may not include).
#pragma once

#include <memory>

#include <glm/vec3.hpp>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::exact {

struct PipeScene {
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  glm::dvec3 axis_start, axis_end;  // the pipe's centre line in world mm
  double radius_mm;
};

// A straight plastic pipe (air inside, wall ~ +100 HU, radius `radius_mm`) along z with three
// rounded polyps on its inner wall, smoothed over about a voxel so the wall has partial-volume
// values. dims are (n, n, nz); spacing (sp_xy, sp_xy, sp_z).
PipeScene make_pipe_scene(int n, int nz, double sp_xy, double sp_z, double radius_mm);

}  // namespace leapcast::exact
