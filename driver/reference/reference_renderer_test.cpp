#include "reference_renderer.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace leapcast {
namespace {

// Air with a tissue slab filling z >= 12: the camera looks at it head on.
std::shared_ptr<const Volume> slab() {
  auto v = std::make_shared<Volume>();
  v->dims = {20, 20, 20};
  v->spacing_mm = {1.0, 1.0, 1.0};
  v->hu.assign(v->voxel_count(), -1000);
  for (int z = 12; z < 20; ++z)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 20; ++x) v->hu[v->index(x, y, z)] = int16_t(100 + 20 * x);
  return v;
}

Camera head_on() {
  Camera c;
  c.position = {9.5, 9.5, 2.0};
  c.look_at = {9.5, 9.5, 10.0};
  c.up = {0, 1, 0};
  c.fov_y_deg = 60;
  return c;
}

Frame render(const std::string& backend, const Effects& e, const RendererOptions& o = {}) {
  auto r = make_renderer(backend, o);
  r->set_volume(slab());
  r->set_transfer_function(transfer_function_preset("wall"));
  r->set_effects(e);
  return r->render(head_on(), 32, 32);
}

TEST(ReferenceRenderer, IsRegisteredAndNeverLeaps) {
  Effects e;
  e.leap = LeapMode::kLossless;
  const Frame f = render("reference", e);
  EXPECT_EQ(f.stats.backend, "reference");
  EXPECT_EQ(f.stats.method, "pure");
  EXPECT_EQ(f.stats.leaps, 0u);
  EXPECT_EQ(f.stats.rays_hit, f.stats.rays);
  EXPECT_DOUBLE_EQ(f.stats.counters.at("step_mm"), e.step_mm / 8);
}

TEST(ReferenceRenderer, OpaqueWallSaturatesAlpha) {
  const Frame f = render("reference", Effects{});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) EXPECT_EQ(f.image.pixel(x, y)[3], 255) << x << "," << y;
}

TEST(ReferenceRenderer, AgreesWithTheFloatBackendAtAFineStep) {
  Effects e;
  e.step_mm = 0.05;
  e.early_termination = 1.0;
  const Frame truth = render("reference", e);
  const Frame sw = render("software", e);
  EXPECT_GT(psnr_rgb(truth.image, sw.image), 35.0);
}

TEST(ReferenceRenderer, ThreadCountDoesNotChangeTheImage) {
  RendererOptions one, two;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(render("reference", Effects{}, one).image.rgba,
            render("reference", Effects{}, two).image.rgba);
}

TEST(ReferenceRenderer, EarlyTerminationIsOptInAndStopsAtItsThreshold) {
  Effects e;
  e.early_termination = 0.5;  // ignored: the truth runs until opaque unless asked otherwise
  RendererOptions o;
  o.params["early_termination"] = "0.9";
  const Frame full = render("reference", e);
  const Frame ert = render("reference", e, o);
  EXPECT_GT(ert.stats.samples, 0u);
  EXPECT_LT(ert.stats.samples, full.stats.samples);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      EXPECT_EQ(full.image.pixel(x, y)[3], 255) << x << "," << y;
      EXPECT_GE(ert.image.pixel(x, y)[3], 229) << x << "," << y;  // 0.9 * 255 rounded
    }
}

TEST(ReferenceRenderer, AbsoluteStepWinsAndBadOptionsAreInputErrors) {
  RendererOptions o;
  o.params["step_mm"] = "0.1";
  EXPECT_DOUBLE_EQ(render("reference", Effects{}, o).stats.counters.at("step_mm"), 0.1);
  for (const auto& [name, value] :
       std::vector<std::pair<std::string, std::string>>{{"lanes", "2"},
                                                        {"oversample", "0"},
                                                        {"step_mm", "x"},
                                                        {"early_termination", "0"},
                                                        {"early_termination", "1.5"}}) {
    RendererOptions bad;
    bad.params[name] = value;
    EXPECT_THROW(make_renderer("reference", bad), InputError) << name;
  }
}

}  // namespace
}  // namespace leapcast
