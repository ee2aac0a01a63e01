#include "reading_panels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "hud_font.hpp"

namespace leapcast::app {

namespace {

void put(Image& img, Rect clip, int x, int y, uint32_t rgb) {
  if (!clip.contains(x, y) || x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  uint8_t* p = img.pixel(x, y);
  p[0] = uint8_t(rgb >> 16);
  p[1] = uint8_t(rgb >> 8);
  p[2] = uint8_t(rgb);
  p[3] = 255;
}

void fill(Image& img, Rect r, uint32_t rgb) {
  for (int y = r.y; y < r.y + r.h; ++y)
    for (int x = r.x; x < r.x + r.w; ++x) put(img, r, x, y, rgb);
}

// Bresenham, clipped to the panel.
void line(Image& img, Rect clip, int x0, int y0, int x1, int y1, uint32_t rgb) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (int guard = 0; guard < 1 << 14; ++guard) {
    put(img, clip, x0, y0, rgb);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

// How a slice panel maps the volume's extent: in-plane axes ua (across) and va (down, flipped for
// z so that the head is at the top), fitted into the panel with the aspect of millimetres kept.
struct SliceMap {
  int ua = 0, va = 1, normal = 2;
  bool flip_v = false;
  glm::dvec3 lo{0.0}, hi{0.0};
  double scale = 1.0, ox = 0.0, oy = 0.0;

  SliceMap(Rect r, const Volume& v, SliceAxis axis) {
    if (axis == SliceAxis::kCoronal) {
      va = 2;
      normal = 1;
      flip_v = true;
    } else if (axis == SliceAxis::kSagittal) {
      ua = 1;
      va = 2;
      normal = 0;
      flip_v = true;
    }
    lo = v.origin_mm - 0.5 * v.spacing_mm;
    hi = v.origin_mm + (glm::dvec3(v.dims) - 0.5) * v.spacing_mm;
    const double wu = hi[ua] - lo[ua], wv = hi[va] - lo[va];
    scale = std::min(double(r.w) / wu, double(r.h) / wv);
    ox = r.x + 0.5 * (r.w - wu * scale);
    oy = r.y + 0.5 * (r.h - wv * scale);
  }
  glm::dvec2 to_px(const glm::dvec3& p) const {
    return {ox + (p[ua] - lo[ua]) * scale, oy + (flip_v ? hi[va] - p[va] : p[va] - lo[va]) * scale};
  }
  glm::dvec3 to_world(double px, double py, double along) const {
    glm::dvec3 p(0.0);
    p[ua] = lo[ua] + (px + 0.5 - ox) / scale;
    const double d = (py + 0.5 - oy) / scale;
    p[va] = flip_v ? hi[va] - d : lo[va] + d;
    p[normal] = along;
    return p;
  }
};

// The ramp's two points: the last transparent point before the first visible one, and that one.
size_t ramp_index(const TransferFunction& tf) {
  const auto& p = tf.points();
  for (size_t k = 1; k < p.size(); ++k)
    if (p[k - 1].alpha == 0.0 && p[k].alpha > 0.0) return k;
  throw InputError("TF '" + tf.name() + "' has no transparent point followed by a visible one");
}

}  // namespace

HuHistogram hu_histogram(const Volume& v, int lo_hu, int hi_hu, int bins) {
  HuHistogram h;
  h.lo_hu = lo_hu;
  h.hi_hu = hi_hu;
  h.counts.assign(size_t(bins), 0);
  const double per = double(bins) / double(hi_hu - lo_hu);
  for (int16_t hu : v.hu) {
    const int b = std::clamp(int(std::floor((hu - lo_hu) * per)), 0, bins - 1);
    ++h.counts[size_t(b)];
  }
  return h;
}

TfRamp ramp_of(const TransferFunction& tf) {
  const size_t k = ramp_index(tf);
  const auto& p = tf.points();
  return {0.5 * (p[k - 1].hu + p[k].hu), p[k].hu - p[k - 1].hu};
}

TransferFunction with_ramp(const TransferFunction& base, TfRamp ramp) {
  const size_t k = ramp_index(base);
  std::vector<TfPoint> p = base.points();
  const double a0 = p[k - 1].hu, a1 = p[k].hu;
  const double w = std::max(1.0, ramp.width_hu);
  const double b0 = ramp.threshold_hu - 0.5 * w, b1 = ramp.threshold_hu + 0.5 * w;
  for (size_t i = 0; i < p.size(); ++i) p[i].hu += i < k ? b0 - a0 : b1 - a1;
  std::string name = base.name();
  if (name.find(" (edited)") == std::string::npos) name += " (edited)";
  return TransferFunction(std::move(p), name);
}

double tf_panel_hu_per_px(Rect r, const HuHistogram& h) {
  return double(h.hi_hu - h.lo_hu) / double(std::max(1, r.w));
}

double tf_panel_hu(Rect r, const HuHistogram& h, int px) {
  return h.lo_hu + (px - r.x + 0.5) * tf_panel_hu_per_px(r, h);
}

void draw_tf_panel(Image& canvas, Rect r, const HuHistogram& hist, const TransferFunction& tf) {
  fill(canvas, r, 0x101418);
  const int strip = 6, top = r.y + 14, bottom = r.y + r.h - strip - 1;
  const uint64_t most = *std::max_element(hist.counts.begin(), hist.counts.end());
  const double scale = most > 0 ? 1.0 / std::log1p(double(most)) : 0.0;
  for (int x = r.x; x < r.x + r.w; ++x) {
    const double hu = tf_panel_hu(r, hist, x);
    const size_t b =
        std::min(hist.counts.size() - 1, size_t(std::max(0.0, (hu - hist.lo_hu) / hist.bin_hu())));
    const int bar = int(std::log1p(double(hist.counts[b])) * scale * (bottom - top));
    line(canvas, r, x, bottom, x, bottom - bar, 0x505860);
    const TfPoint c = tf.evaluate(hu);
    const uint32_t rgb = uint32_t(c.r * 255) << 16 | uint32_t(c.g * 255) << 8 | uint32_t(c.b * 255);
    for (int y = bottom + 1; y < r.y + r.h; ++y) put(canvas, r, x, y, c.alpha > 0 ? rgb : 0);
  }
  // The opacity curve, per mm of ray, 0 at the bottom and 1 at the top.
  int px = -1, py = 0;
  for (int x = r.x; x < r.x + r.w; ++x) {
    const int y =
        bottom - int(std::lround(tf.evaluate(tf_panel_hu(r, hist, x)).alpha * (bottom - top)));
    if (px >= 0) line(canvas, r, px, py, x, y, 0xffe060);
    px = x;
    py = y;
  }
  // A TF without a transparent prefix (air-opaque) has no ramp to mark or edit.
  char label[160];
  try {
    const TfRamp ramp = ramp_of(tf);
    const int tx = r.x + int((ramp.threshold_hu - hist.lo_hu) / tf_panel_hu_per_px(r, hist));
    line(canvas, r, tx, top, tx, bottom, 0x40e0ff);
    std::snprintf(label, sizeof label,
                  "TF %s: threshold %.0f HU, width %.0f HU   ([ ] move, ; ' width, drag)",
                  tf.name().c_str(), ramp.threshold_hu, ramp.width_hu);
  } catch (const InputError&) {
    std::snprintf(label, sizeof label, "TF %s: no opacity ramp to edit", tf.name().c_str());
  }
  draw_text(canvas, r.x + 4, r.y + 1, label, 1, 0xd0d0d0);
}

void draw_slice(Image& canvas, Rect r, const Volume& v, SliceAxis axis, const Camera& cam) {
  fill(canvas, r, 0x000000);
  const SliceMap m(r, v, axis);
  const double along = cam.position[m.normal];
  for (int py = r.y; py < r.y + r.h; ++py) {
    for (int px = r.x; px < r.x + r.w; ++px) {
      const glm::dvec3 ijk = glm::round(v.index_of_world(m.to_world(px, py, along)));
      if (!v.contains(int(ijk.x), int(ijk.y), int(ijk.z))) continue;
      const double hu = v.at(int(ijk.x), int(ijk.y), int(ijk.z));
      const auto g = uint32_t(std::clamp((hu - (-300.0 - 800.0)) / 1600.0, 0.0, 1.0) * 255.0);
      put(canvas, r, px, py, g << 16 | g << 8 | g);
    }
  }
  // The view cone: the view direction in the slice's plane, opened by half the field of view.
  const glm::dvec2 c = m.to_px(cam.position);
  const glm::dvec3 fwd = glm::normalize(cam.look_at - cam.position);
  glm::dvec2 d(fwd[m.ua], m.flip_v ? -fwd[m.va] : fwd[m.va]);
  if (glm::length(d) > 0.2) {
    d = glm::normalize(d);
    const double half = 0.5 * cam.fov_y_deg * 3.14159265358979 / 180.0;
    const double len = 0.3 * std::min(r.w, r.h);
    for (double s : {-1.0, 1.0}) {
      const double a = s * half;
      const glm::dvec2 e(d.x * std::cos(a) - d.y * std::sin(a),
                         d.x * std::sin(a) + d.y * std::cos(a));
      line(canvas, r, int(c.x), int(c.y), int(c.x + len * e.x), int(c.y + len * e.y), 0x40ff60);
    }
  }
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) put(canvas, r, int(c.x) + dx, int(c.y) + dy, 0xffe040);
  const char* names[] = {"axial", "coronal", "sagittal"};
  draw_text(canvas, r.x + 3, r.y + 2, names[int(axis)], 1, 0xa0c0ff);
}

glm::dvec3 slice_point(Rect r, const Volume& v, SliceAxis axis, const Camera& cam, int px, int py) {
  const SliceMap m(r, v, axis);
  return m.to_world(px, py, cam.position[m.normal]);
}

bool nearest_clear_point(const DistanceField& f, glm::dvec3 origin_mm, glm::dvec3 world,
                         double clearance_mm, double radius_mm, glm::dvec3* out) {
  const glm::dvec3 c = (world - origin_mm) / f.spacing_mm;
  const glm::ivec3 lo =
      glm::max(glm::ivec3(glm::floor(c - radius_mm / f.spacing_mm)), glm::ivec3(0));
  const glm::ivec3 hi = glm::min(glm::ivec3(glm::ceil(c + radius_mm / f.spacing_mm)), f.dims - 1);
  double best = radius_mm * radius_mm;
  bool found = false;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        if (f.at(x, y, z) < clearance_mm) continue;
        const glm::dvec3 p = origin_mm + glm::dvec3(x, y, z) * f.spacing_mm;
        const glm::dvec3 d = p - world;
        const double d2 = glm::dot(d, d);
        if (d2 <= best) {
          best = d2;
          *out = p;
          found = true;
        }
      }
  return found;
}

}  // namespace leapcast::app
