#include "leapcast/surface.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <glm/geometric.hpp>

namespace leapcast::software {
namespace {

// The world direction of pixel (px, py) exactly as camera.hpp defines it.
glm::dvec3 pixel_ray(const Camera& cam, int px, int py, int w, int h) {
  const CameraBasis b = camera_basis(cam);
  const double sx = (2.0 * (px + 0.5) / w - 1.0) * b.tan_half_fov * double(w) / double(h);
  const double sy = (1.0 - 2.0 * (py + 0.5) / h) * b.tan_half_fov;
  return glm::normalize(b.forward + sx * b.right + sy * b.up);
}

// A ball of radius r (12-bit value 2000 inside, falling 100 per mm), or its complement.
Volume ball(double r, bool hollow) {
  Volume v;
  v.dims = {41, 41, 41};
  v.spacing_mm = {1, 1, 1};
  v.origin_mm = {-20, -20, -20};
  v.hu.resize(v.voxel_count());
  for (int z = 0; z < 41; ++z) {
    for (int y = 0; y < 41; ++y) {
      for (int x = 0; x < 41; ++x) {
        const double d = glm::length(v.world_of_index({x, y, z})) - r;
        const double s = std::clamp(1000.0 + (hollow ? 100.0 : -100.0) * d, 0.0, 4095.0);
        v.hu[v.index(x, y, z)] = int16_t(std::lround(s) + Volume::kMinHu);
      }
    }
  }
  return v;
}

TEST(DepthRaster, PlaneFacingTheCameraHasTheExactRayDistance) {
  SurfaceMesh m;
  // The plane z = 10 wound so that its normal points to -z, at the eye.
  m.vertices = {{-100, -100, 10}, {100, 100, 10}, {100, -100, 10}, {-100, 100, 10}};
  m.triangles = {{0, 1, 2}, {0, 3, 1}};
  EXPECT_LT(glm::dot(glm::cross(m.vertices[1] - m.vertices[0], m.vertices[2] - m.vertices[0]),
                     glm::vec3(0, 0, 1)),
            0.0f);
  Camera cam;
  cam.position = {0.3, -0.2, 0};
  cam.look_at = {0.3, -0.2, 1};
  cam.fov_y_deg = 70;
  const int w = 33, h = 21;
  const DepthImage d = rasterise_depth(m, cam, w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 r = pixel_ray(cam, x, y, w, h);
      ASSERT_GE(d.triangle[d.index(x, y)], 0) << x << "," << y;
      EXPECT_NEAR(d.depth[d.index(x, y)], 10.0 / r.z, 1e-5 * 10.0 / r.z) << x << "," << y;
      EXPECT_EQ(d.front[d.index(x, y)], 1);
    }
  }
  // Seen from behind the same plane is a back face.
  cam.position = {0, 0, 20};
  cam.look_at = {0, 0, 0};
  const DepthImage back = rasterise_depth(m, cam, w, h);
  EXPECT_EQ(back.front[back.index(w / 2, h / 2)], 0);
  EXPECT_NEAR(back.depth[back.index(w / 2, h / 2)], 10.0, 1e-3);
}

TEST(DepthRaster, TriangleThroughTheEyePlaneIsClippedNotDropped) {
  SurfaceMesh m;
  // A wall at x = 2 reaching from behind the eye to far in front.
  m.vertices = {{2, -50, -50}, {2, 50, -50}, {2, 0, 100}};
  m.triangles = {{0, 1, 2}};
  Camera cam;
  cam.position = {0, 0, 0};
  cam.look_at = {0, 0, 1};
  const DepthImage d = rasterise_depth(m, cam, 40, 40);
  // right = forward x up = -x here, so the left half of the image looks at the wall, at
  // 2 / (x component of the ray).
  const glm::dvec3 r = pixel_ray(cam, 5, 20, 40, 40);
  ASSERT_GT(r.x, 0.0);
  ASSERT_GE(d.triangle[d.index(5, 20)], 0);
  EXPECT_NEAR(d.depth[d.index(5, 20)], 2.0 / r.x, 1e-4);
  EXPECT_LT(d.triangle[d.index(35, 20)], 0);
  EXPECT_TRUE(std::isinf(d.depth[d.index(35, 20)]));
}

TEST(DepthRaster, BallSeenFromOutsideMatchesTheSphereWithinTheMeshError) {
  const double r = 12.0;
  const SurfaceMesh m = extract_surface(ball(r, false), 1000.0);
  Camera cam;
  cam.position = {3, -40, 5};
  cam.look_at = {0, 0, 0};
  cam.up = {0, 0, 1};
  cam.fov_y_deg = 50;
  const int w = 64, h = 48;
  const DepthImage d = rasterise_depth(m, cam, w, h);
  int hits = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::dvec3 dir = pixel_ray(cam, x, y, w, h);
      // Ray-sphere: |e + t d|^2 = r^2.
      const double bq = glm::dot(cam.position, dir);
      const double cq = glm::dot(cam.position, cam.position) - r * r;
      const double disc = bq * bq - cq;
      const size_t i = d.index(x, y);
      if (disc > 4.0 * r * 0.1) {  // well inside the silhouette
        const double t = -bq - std::sqrt(disc);
        ASSERT_GE(d.triangle[i], 0) << x << "," << y;
        // Chords lie inside the sphere, at most ~h^2/(8r) deeper (a bound of 0.1 mm here); the
        // field rounded to integers moves vertices by up to 0.005 mm either way.
        EXPECT_GE(d.depth[i], t - 0.02) << x << "," << y;
        EXPECT_LE(d.depth[i],
                  t + 0.1 / std::fabs(glm::dot(dir, glm::normalize(cam.position + t * dir))))
            << x << "," << y;
        EXPECT_EQ(d.front[i], 1);
        ++hits;
      } else if (disc < 0.0) {
        EXPECT_LT(d.triangle[i], 0) << x << "," << y;
      }
    }
  }
  EXPECT_GT(hits, 500);

  const float pink[3] = {0.9f, 0.6f, 0.55f};
  Lighting l;
  const Image img = shade_surface(m, d, cam, l, pink);
  EXPECT_EQ(img.pixel(0, 0)[3], 0);
  // Near the centre the surface faces the headlight: c ~ 1.
  const uint8_t* c = img.pixel(w / 2, h / 2);
  EXPECT_EQ(c[3], 255);
  EXPECT_NEAR(c[0], 255.0 * std::min(1.0, 0.9 * (l.ambient + l.diffuse) + l.specular), 6.0);
}

TEST(DepthRaster, InsideACavityEveryPixelSeesAFrontFace) {
  const SurfaceMesh m = extract_surface(ball(15.0, true), 1000.0);
  Camera cam;
  cam.position = {2, 1, -3};
  cam.look_at = {5, 2, 8};
  cam.fov_y_deg = 100;
  const DepthImage d = rasterise_depth(m, cam, 50, 40);
  for (size_t i = 0; i < d.depth.size(); ++i) {
    ASSERT_GE(d.triangle[i], 0) << i;
    EXPECT_EQ(d.front[i], 1) << i;
    EXPECT_LT(d.depth[i], 15.0 + glm::length(cam.position) + 0.1);
  }
  // From outside the region every nearest face is a front face, so culling back faces changes
  // nothing.
  const DepthImage culled = rasterise_depth(m, cam, 50, 40, true);
  EXPECT_EQ(culled.depth, d.depth);
  EXPECT_EQ(culled.triangle, d.triangle);
  EXPECT_EQ(culled.front, d.front);
}

TEST(DepthRaster, ResultDoesNotDependOnTheThreadCount) {
  const SurfaceMesh m = extract_surface(ball(15.0, true), 1000.0);
  Camera cam;
  cam.position = {2, 1, -3};
  cam.look_at = {5, 2, 8};
  DepthImage one, two;
  tbb::task_arena(1).execute([&] { one = rasterise_depth(m, cam, 64, 64); });
  tbb::task_arena(2).execute([&] { two = rasterise_depth(m, cam, 64, 64); });
  EXPECT_EQ(one.depth, two.depth);
  EXPECT_EQ(one.triangle, two.triangle);
  EXPECT_EQ(one.front, two.front);
}

TEST(DepthRaster, RejectsABadSize) {
  EXPECT_THROW(rasterise_depth(SurfaceMesh{}, Camera{}, 0, 10), InputError);
}

}  // namespace
}  // namespace leapcast::software
