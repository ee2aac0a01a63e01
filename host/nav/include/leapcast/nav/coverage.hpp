// Wall coverage: which parts of the lumen wall the fly-through has shown.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/image.hpp"

namespace leapcast::nav {

// The wall surface is the set of voxel faces between a lumen voxel (Ds > 0) and a non-lumen
// voxel. Face bit 2a of a wall voxel is its face on the -a side (the lumen neighbour is at
// v - e_a), bit 2a+1 the +a side. A face's area is the product of the other two spacings, so for
// walls aligned with the grid the total is exact; for oblique walls it overstates the area by
// up to sqrt(3) in the same way for seen and unseen parts, which leaves the fractions fair.
struct MissedRegion {
  double area_mm2 = 0.0;
  size_t faces = 0;
  glm::dvec3 centroid_mm{0.0};
  glm::ivec3 bbox_min{0}, bbox_max{0};
  // A camera position from the path that sees the region's face nearest the centroid (unblocked
  // line of sight, face turned toward it), the nearest such; -1 if none does.
  int frame = -1;
  glm::dvec3 look_dir{0.0};  // from that position toward the face
  double distance_mm = 0.0;
};

struct RayHit {
  bool hit = false;
  glm::ivec3 voxel{0};
  int face_bit = -1;
  double t_mm = 0.0;
};

class WallCoverage {
 public:
  WallCoverage(std::shared_ptr<const DistanceField> ds, glm::dvec3 origin_mm);

  // Casts one ray per pixel of a width x height frame of `camera` (the pixel directions of
  // camera.hpp) and marks the first wall face each ray meets. Returns the faces newly seen.
  size_t add_view(const Camera& camera, int width, int height);

  // The first wall face along a ray from a lumen point (leaping by Ds, then exact voxel traversal).
  RayHit cast(const glm::dvec3& from_mm, const glm::dvec3& dir) const;

  double total_area_mm2() const { return total_area_; }
  double seen_area_mm2() const;
  double seen_fraction() const { return total_area_ > 0 ? seen_area_mm2() / total_area_ : 0.0; }
  // Connected (26-neighbour, by voxel) groups of unseen faces, largest first; regions smaller than
  // min_area_mm2 are counted in the area but not listed. `path` is searched for a viewpoint.
  std::vector<MissedRegion> missed_regions(const std::vector<Camera>& path, double min_area_mm2,
                                           size_t max_regions = 64) const;
  void clear_seen();

  const std::vector<uint8_t>& wall_faces() const { return wall_; }
  const std::vector<uint8_t>& seen_faces() const { return seen_; }
  glm::ivec3 dims() const { return ds_->dims; }

  // A "glass colon" overview: an orthographic projection along `axis` (0, 1 or 2) of the wall
  // voxels, each composited with a little opacity, white where every face was seen and red where
  // a face was missed. Pixels are square at the smallest spacing of the other two axes.
  Image overview(int axis, double opacity = 0.08) const;

 private:
  double face_area(int bit) const;
  std::shared_ptr<const DistanceField> ds_;
  glm::dvec3 origin_;
  std::vector<uint8_t> wall_, seen_;
  double total_area_ = 0.0;
};

}  // namespace leapcast::nav
