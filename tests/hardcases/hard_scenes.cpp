#include "hard_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "exact_renderer.hpp"
#include "leapcast/edt.hpp"
#include "software_renderer.hpp"
#ifdef LEAPCAST_WITH_HW
#include "leapcast/sc/rtl_units.hpp"
#endif

namespace leapcast::hardcases {

std::shared_ptr<const DistanceField> lumen_field(const Volume& volume) {
  std::vector<uint8_t> lumen(volume.voxel_count());
  for (size_t i = 0; i < lumen.size(); ++i) lumen[i] = volume.hu[i] < -700 ? 1 : 0;
  auto f = std::make_shared<DistanceField>();
  f->dims = volume.dims;
  f->spacing_mm = volume.spacing_mm;
  f->ds_mm = euclidean_distance_mm(lumen, volume.dims, volume.spacing_mm);
  f->lumen_max_hu = Volume::kMinHu;
  for (size_t i = 0; i < lumen.size(); ++i) {
    if (lumen[i]) f->lumen_max_hu = std::max<int>(f->lumen_max_hu, volume.hu[i]);
  }
  f->lumen_threshold_hu = -700;
  return f;
}

World make_world(glm::ivec3 dims, glm::dvec3 spacing,
                 const std::function<int16_t(int, int, int)>& hu) {
  auto v = std::make_shared<Volume>();
  v->dims = dims;
  v->spacing_mm = spacing;
  v->hu.resize(v->voxel_count());
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) v->hu[v->index(x, y, z)] = hu(x, y, z);
  World w;
  w.field = lumen_field(*v);
  w.volume = std::move(v);
  return w;
}

World closed_box(glm::ivec3 dims, glm::dvec3 spacing, int shell) {
  return make_world(dims, spacing, [=](int x, int y, int z) {
    const bool wall = x < shell || y < shell || z < shell || x >= dims.x - shell ||
                      y >= dims.y - shell || z >= dims.z - shell;
    return wall ? kTissue : kAir;
  });
}

World floor_slab(glm::ivec3 dims, glm::dvec3 spacing, int wall_z) {
  return make_world(dims, spacing, [=](int, int, int z) { return z >= wall_z ? kTissue : kAir; });
}

uint64_t iteration_bound(const Volume& volume, double step_mm) {
  const double diagonal = glm::length((glm::dvec3(volume.dims) + 1.0) * volume.spacing_mm);
  return uint64_t(std::floor(diagonal / step_mm)) + 1;
}

std::vector<std::string> backends() {
  std::vector<std::string> out;
  for (const std::string& n : renderer_names()) {
#ifdef LEAPCAST_WITH_HW
    if (n == "rtl" && !sc::rtl_units_available()) continue;
#endif
    out.push_back(n);
  }
  return out;
}

bool is_fixed_point(const std::string& b) {
  return b == "exact" || b == "systemc" || b == "rtl";
}

namespace {
bool is_simulator(const std::string& b) {
  return b == "systemc" || b == "rtl";
}
}  // namespace

Rendered render(const std::string& backend, const Case& c, LeapMode mode) {
  auto r = make_renderer(backend);
  r->set_volume(c.world.volume);
  r->set_distance_field(c.world.field);
  r->set_transfer_function(c.custom_tf ? *c.custom_tf : transfer_function_preset(c.tf));
  r->set_lighting(Lighting{});
  Effects e = c.effects;
  e.leap = mode;
  r->set_effects(e);
  Rendered out;
  if (auto* sw = dynamic_cast<software::SoftwareRenderer*>(r.get())) {
    out.frame = sw->render_with_iterations(c.camera, c.width, c.height, &out.ray_iterations);
  } else if (auto* ex = dynamic_cast<exact::ExactRenderer*>(r.get())) {
    std::vector<dp::RayResult> rays;
    out.frame = ex->render_rays(c.camera, c.width, c.height, &rays);
    for (const auto& ray : rays) out.ray_iterations.push_back(ray.iterations);
  } else {
    out.frame = r->render(c.camera, c.width, c.height);
  }
  return out;
}

namespace {

void check_frame(const Rendered& r, uint64_t bound, const std::string& what) {
  const FrameStats& s = r.frame.stats;
  EXPECT_EQ(r.frame.image.rgba.size(), s.rays * 4) << what;
  EXPECT_TRUE(std::isfinite(s.ms) && std::isfinite(s.empty_vox_sum)) << what;
  for (const auto& [name, v] : s.counters) EXPECT_TRUE(std::isfinite(v)) << what << " " << name;
  if (auto it = s.counters.find("nonfinite_pixels"); it != s.counters.end()) {
    EXPECT_EQ(it->second, 0.0) << what;
  }
  EXPECT_LE(s.iterations, s.rays * bound) << what << " bound " << bound << "/ray";
  EXPECT_LE(s.samples + s.leaps, s.iterations) << what;
  EXPECT_LE(s.shaded, s.samples) << what;
  uint32_t worst = 0;
  for (uint32_t it : r.ray_iterations) worst = std::max(worst, it);
  EXPECT_LE(worst, bound) << what << ": the worst ray";
}

}  // namespace

void check_case(const Case& c, const std::string& where, const std::vector<std::string>& only) {
  const std::string tag = where + c.name;
  Case hw = c;
  hw.width = hw.height = c.hw_size;
  const uint64_t bound = iteration_bound(*c.world.volume, c.effects.step_mm);
  Rendered exact_hw[2];
  bool have_exact_hw = false;
  for (const std::string& b : backends()) {
    if (!only.empty() && std::find(only.begin(), only.end(), b) == only.end()) continue;
    const Case& k = is_simulator(b) ? hw : c;
    const std::string what = tag + " [" + b + "]";
    if (b == "reference") {
      const Rendered ref = render(b, k, LeapMode::kPure);
      check_frame(ref, iteration_bound(*c.world.volume, ref.frame.stats.counters.at("step_mm")),
                  what);
      continue;
    }
    const Rendered pure = render(b, k, LeapMode::kPure);
    const Rendered leap = render(b, k, LeapMode::kLossless);
    const Rendered paper = render(b, k, LeapMode::kPaper);
    check_frame(pure, bound, what + " pure");
    check_frame(leap, bound, what + " leap");
    check_frame(paper, bound, what + " paper");
    EXPECT_EQ(leap.frame.image.rgba, pure.frame.image.rgba) << what << ": leap != pure";
    EXPECT_LE(leap.frame.stats.iterations, pure.frame.stats.iterations) << what;
    EXPECT_EQ(leap.frame.stats.shaded, pure.frame.stats.shaded) << what;
    ASSERT_EQ(leap.ray_iterations.size(), pure.ray_iterations.size()) << what;
    for (size_t i = 0; i < leap.ray_iterations.size(); ++i) {
      EXPECT_LE(leap.ray_iterations[i], pure.ray_iterations[i]) << what << " ray " << i;
    }
    const std::string& st = leap.frame.stats.leap_status;
    EXPECT_TRUE(st == "valid" || st == "fallback-pure" || st == "rebuilt") << what << " " << st;
    if (st == "fallback-pure") {
      EXPECT_EQ(leap.frame.stats.leaps, 0u) << what;
    }

    if (b == "exact" && !have_exact_hw) {
      exact_hw[0] =
          c.hw_size == c.width && c.hw_size == c.height ? pure : render(b, hw, LeapMode::kPure);
      exact_hw[1] =
          c.hw_size == c.width && c.hw_size == c.height ? leap : render(b, hw, LeapMode::kLossless);
      have_exact_hw = true;
    }
    if (is_simulator(b)) {
      ASSERT_TRUE(have_exact_hw) << "exact must come before " << b;
      const Rendered* mine[2] = {&pure, &leap};
      for (int m = 0; m < 2; ++m) {
        const FrameStats &a = mine[m]->frame.stats, &e = exact_hw[m].frame.stats;
        const std::string mw = what + (m ? " leap" : " pure") + " vs exact";
        EXPECT_EQ(mine[m]->frame.image.rgba, exact_hw[m].frame.image.rgba) << mw;
        EXPECT_EQ(a.iterations, e.iterations) << mw;
        EXPECT_EQ(a.samples, e.samples) << mw;
        EXPECT_EQ(a.leaps, e.leaps) << mw;
        EXPECT_EQ(a.shaded, e.shaded) << mw;
        EXPECT_EQ(a.terminated_early, e.terminated_early) << mw;
        EXPECT_EQ(a.leap_status, e.leap_status) << mw;
      }
    }
  }
}

}  // namespace leapcast::hardcases
