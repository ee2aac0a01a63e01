#include "leapcast/surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "leapcast/image.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {
namespace software {

namespace {

constexpr double kNear = 1e-3;  // mm in front of the eye
constexpr float kInf = std::numeric_limits<float>::infinity();

struct View {
  CameraBasis b;
  glm::dvec3 eye;
  int w = 0, h = 0;
  double sx_scale = 0, sy_scale = 0;  // tan(fov/2) * aspect, tan(fov/2)

  glm::dvec3 to_camera(const glm::dvec3& p) const {
    const glm::dvec3 d = p - eye;
    return {glm::dot(d, b.right), glm::dot(d, b.up), glm::dot(d, b.forward)};
  }
  // Continuous pixel coordinates of a camera-space point with z > 0: pixel (px, py) has its
  // centre at (px + 0.5, py + 0.5).
  glm::dvec2 to_pixel(const glm::dvec3& c) const {
    const double sx = c.x / c.z, sy = c.y / c.z;
    return {(sx / sx_scale + 1.0) * 0.5 * w, (1.0 - sy / sy_scale) * 0.5 * h};
  }
  // The camera-space direction (sx, sy, 1) of pixel centre (px, py).
  glm::dvec3 pixel_dir(int px, int py) const {
    return {(2.0 * (px + 0.5) / w - 1.0) * sx_scale, (1.0 - 2.0 * (py + 0.5) / h) * sy_scale, 1.0};
  }
};

View make_view(const Camera& camera, int width, int height) {
  if (width < 1 || width > kMaxImageSide || height < 1 || height > kMaxImageSide) {
    const std::string m = std::to_string(kMaxImageSide);
    throw InputError("depth raster: image size must be in [1, " + m + "] x [1, " + m + "]");
  }
  View v;
  v.b = camera_basis(camera);  // validates
  v.eye = camera.position;
  v.w = width;
  v.h = height;
  v.sy_scale = v.b.tan_half_fov;
  v.sx_scale = v.b.tan_half_fov * double(width) / double(height);
  return v;
}

struct Buffers {
  std::vector<float> depth;
  std::vector<int32_t> tri;
  std::vector<uint8_t> front;
};

// Better = nearer, ties to the lower triangle index (thread-count independent).
bool better(float d, int32_t t, float od, int32_t ot) {
  return d < od || (d == od && ot >= 0 && t < ot);
}

// Rasterises one convex polygon (camera space, all z >= kNear) lying in the plane n.c = k into
// the camera-z buffer: z = k / (n.(sx, sy, 1)) at each covered pixel centre.
void raster_polygon(const View& v, const glm::dvec3* poly, int n, const glm::dvec3& normal,
                    double k, int32_t tri, uint8_t front, Buffers& buf) {
  glm::dvec2 p[4];
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (int i = 0; i < n; ++i) {
    p[i] = v.to_pixel(poly[i]);
    xmin = std::min(xmin, p[i].x);
    xmax = std::max(xmax, p[i].x);
    ymin = std::min(ymin, p[i].y);
    ymax = std::max(ymax, p[i].y);
  }
  // Pixel centres px + 0.5 inside [xmin, xmax].
  const int x0 = std::max(0, int(std::ceil(std::max(xmin - 0.5, -1.0))));
  const int x1 = std::min(v.w - 1, int(std::floor(std::min(xmax - 0.5, double(v.w)))));
  const int y0 = std::max(0, int(std::ceil(std::max(ymin - 0.5, -1.0))));
  const int y1 = std::min(v.h - 1, int(std::floor(std::min(ymax - 0.5, double(v.h)))));
  if (x0 > x1 || y0 > y1) return;
  double area = 0.0;
  for (int i = 0; i < n; ++i) {
    const glm::dvec2 &a = p[i], &b = p[(i + 1) % n];
    area += a.x * b.y - b.x * a.y;
  }
  if (area == 0.0) return;
  const double sign = area > 0 ? 1.0 : -1.0;
  // Each edge from its lexicographically smaller end, so that the polygon on the other side of a
  // shared edge computes exactly the opposite value: with the inclusive test no pixel centre falls
  // between them (a crack would show the next surface and start the ray too late).
  glm::dvec2 eo[4], ed[4];
  double es[4];
  for (int i = 0; i < n; ++i) {
    const glm::dvec2 &a = p[i], &b = p[(i + 1) % n];
    const bool swap = b.x < a.x || (b.x == a.x && b.y < a.y);
    eo[i] = swap ? b : a;
    ed[i] = swap ? a - b : b - a;
    es[i] = swap ? -sign : sign;
  }
  // n.(sx, sy, 1) is affine in the pixel position: step it.
  const glm::dvec3 d00 = v.pixel_dir(0, 0);
  const double ndx = normal.x * 2.0 * v.sx_scale / v.w, ndy = -normal.y * 2.0 * v.sy_scale / v.h;
  const double nd0 = glm::dot(normal, d00);
  for (int y = y0; y <= y1; ++y) {
    const double cy = y + 0.5;
    double nd = nd0 + ndy * y + ndx * x0;
    float* depth = buf.depth.data() + size_t(y) * size_t(v.w);
    int32_t* tris = buf.tri.data() + size_t(y) * size_t(v.w);
    uint8_t* fronts = buf.front.data() + size_t(y) * size_t(v.w);
    for (int x = x0; x <= x1; ++x) {
      const double cx = x + 0.5;
      bool in = true;
      for (int i = 0; i < n && in; ++i) {
        in = es[i] * (ed[i].x * (cy - eo[i].y) - ed[i].y * (cx - eo[i].x)) >= 0.0;
      }
      if (in && nd != 0.0) {
        const double z = k / nd;
        const float zf = float(z);
        if (z > 0.0 && better(zf, tri, depth[x], tris[x])) {
          depth[x] = zf;
          tris[x] = tri;
          fronts[x] = front;
        }
      }
      nd += ndx;
    }
  }
}

}  // namespace
}  // namespace software

DepthImage rasterise_depth(const SurfaceMesh& mesh, const Camera& camera, int width, int height,
                           bool cull_back) {
  using namespace software;
  const View v = make_view(camera, width, height);
  const size_t npix = size_t(width) * size_t(height);
  std::vector<glm::dvec3> cam(mesh.vertices.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cam.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i) {
                        cam[i] = v.to_camera(glm::dvec3(mesh.vertices[i]));
                      }
                    });
  tbb::enumerable_thread_specific<Buffers> local([&] {
    return Buffers{std::vector<float>(npix, kInf), std::vector<int32_t>(npix, -1),
                   std::vector<uint8_t>(npix, 0)};
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangles.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      Buffers& buf = local.local();
                      for (size_t t = r.begin(); t < r.end(); ++t) {
                        const glm::uvec3 tv = mesh.triangles[t];
                        const glm::dvec3 c[3] = {cam[tv.x], cam[tv.y], cam[tv.z]};
                        if (c[0].z < kNear && c[1].z < kNear && c[2].z < kNear) continue;
                        const glm::dvec3 normal = glm::cross(c[1] - c[0], c[2] - c[0]);
                        const double k = glm::dot(normal, c[0]);
                        // (right, up, forward) is a left-handed frame (right = forward x up), so
                        // this normal is the world normal mirrored: the triangle faces the eye at
                        // the origin when k > 0.
                        const uint8_t front = k > 0.0 ? 1 : 0;
                        if (cull_back && !front) continue;
                        // Clip at z = kNear (Sutherland-Hodgman, one plane): at most 4 vertices.
                        glm::dvec3 poly[4];
                        int n = 0;
                        for (int i = 0; i < 3; ++i) {
                          const glm::dvec3 &a = c[i], &b = c[(i + 1) % 3];
                          const bool ain = a.z >= kNear, bin = b.z >= kNear;
                          if (ain) poly[n++] = a;
                          // From the end in front, so that the triangle across this edge gets
                          // the same point.
                          const glm::dvec3 &f = ain ? a : b, &o = ain ? b : a;
                          if (ain != bin) poly[n++] = f + (o - f) * ((kNear - f.z) / (o.z - f.z));
                        }
                        if (n >= 3) raster_polygon(v, poly, n, normal, k, int32_t(t), front, buf);
                      }
                    });

  DepthImage out;
  out.width = width;
  out.height = height;
  out.depth.assign(npix, kInf);
  out.triangle.assign(npix, -1);
  out.front.assign(npix, 0);
  for (const Buffers& b : local) {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, npix, 16384), [&](const tbb::blocked_range<size_t>& r) {
          for (size_t i = r.begin(); i < r.end(); ++i) {
            if (b.tri[i] >= 0 && better(b.depth[i], b.tri[i], out.depth[i], out.triangle[i])) {
              out.depth[i] = b.depth[i];
              out.triangle[i] = b.tri[i];
              out.front[i] = b.front[i];
            }
          }
        });
  }
  // The buffers compare camera z (along one pixel ray, z and distance order alike); the caller
  // wants the distance along the unit ray.
  tbb::parallel_for(0, height, [&](int y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = out.index(x, y);
      if (out.triangle[i] >= 0)
        out.depth[i] = float(double(out.depth[i]) * glm::length(v.pixel_dir(x, y)));
    }
  });
  return out;
}

Image shade_surface(const SurfaceMesh& mesh, const DepthImage& depth, const Camera& camera,
                    const Lighting& lighting, const float rgb[3]) {
  using namespace software;
  const View v = make_view(camera, depth.width, depth.height);
  std::vector<glm::dvec3> vn(mesh.vertices.size(), glm::dvec3(0.0));
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 p0(mesh.vertices[t.x]), p1(mesh.vertices[t.y]), p2(mesh.vertices[t.z]);
    const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);  // length = 2 * area: area weighting
    vn[t.x] += n;
    vn[t.y] += n;
    vn[t.z] += n;
  }
  Image img(depth.width, depth.height);
  tbb::parallel_for(0, depth.height, [&](int y) {
    for (int x = 0; x < depth.width; ++x) {
      const int32_t ti = depth.triangle[depth.index(x, y)];
      if (ti < 0) continue;
      const glm::uvec3 t = mesh.triangles[size_t(ti)];
      const glm::dvec3 c = v.pixel_dir(x, y);
      const glm::dvec3 d =
          glm::normalize(c.x * v.b.right + c.y * v.b.up + c.z * v.b.forward);  // world ray
      // Barycentrics of the ray's hit (Moller-Trumbore without the range tests: the rasteriser
      // already decided the pixel is covered).
      const glm::dvec3 p0(mesh.vertices[t.x]), p1(mesh.vertices[t.y]), p2(mesh.vertices[t.z]);
      const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
      const double det = glm::dot(e1, pv);
      double b1 = 1.0 / 3.0, b2 = 1.0 / 3.0;
      if (det != 0.0) {
        const glm::dvec3 tv = v.eye - p0, qv = glm::cross(tv, e1);
        b1 = std::clamp(glm::dot(tv, pv) / det, 0.0, 1.0);
        b2 = std::clamp(glm::dot(d, qv) / det, 0.0, 1.0 - b1);
      }
      glm::dvec3 n = (1.0 - b1 - b2) * vn[t.x] + b1 * vn[t.y] + b2 * vn[t.z];
      const double len = glm::length(n);
      const double cosine = len > 0.0 ? std::min(1.0, std::fabs(glm::dot(n, d)) / len) : 1.0;
      const double light = lighting.ambient + lighting.diffuse * cosine;
      const double spec = lighting.specular * std::pow(cosine, lighting.shininess);
      uint8_t* px = img.pixel(x, y);
      for (int ch = 0; ch < 3; ++ch) {
        const double val = std::min(1.0, double(rgb[ch]) * light + spec);
        px[ch] = uint8_t(std::lround(255.0 * val));
      }
      px[3] = 255;
    }
  });
  return img;
}

}  // namespace leapcast
