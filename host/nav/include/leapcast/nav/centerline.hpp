// The centerline: a penalised shortest path through the lumen, smoothed and resampled evenly.
#pragma once

#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "leapcast/fields.hpp"

namespace leapcast::nav {

struct CenterlineOptions {
  // Endpoints in world mm; when absent they are the two farthest-apart points of the lumen
  // (geodesically) among voxels with at least min_clearance_mm of clearance.
  std::optional<glm::dvec3> start_mm, end_mm;
  // Cost per edge ~ length / (Ds + eps)^p (see GeodesicOptions).
  double penalty_power = 2.0;
  double eps_mm = 0.5;
  // No point of the centerline comes closer to the wall than this (trilinear Ds).
  double min_clearance_mm = 1.0;
  double step_mm = 1.0;        // spacing of the resampled points
  int smooth_iterations = 40;  // constrained Laplacian passes
  double smooth_weight = 0.5;
};

struct Centerline {
  std::vector<glm::dvec3> points_mm;  // evenly spaced, start to end
  std::vector<double> clearance_mm;   // trilinear Ds at each point
  double length_mm = 0.0;
  double min_clearance_mm = 0.0;
  glm::ivec3 start_voxel{0}, end_voxel{0};
  size_t raw_voxels = 0;  // length of the Dijkstra voxel path
};

// Throws InputError when the field has no voxel with the required clearance, or the endpoints
// are not connected through such voxels.
Centerline extract_centerline(const DistanceField& ds, glm::dvec3 origin_mm,
                              const CenterlineOptions& options = {});

// Points evenly spaced by arc length along a polyline (the last point is kept).
std::vector<glm::dvec3> resample_polyline(const std::vector<glm::dvec3>& pts, double step);
double polyline_length(const std::vector<glm::dvec3>& pts);

}  // namespace leapcast::nav
