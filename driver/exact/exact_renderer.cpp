#include "exact_renderer.hpp"

#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "backends.hpp"

namespace leapcast::exact {

namespace {

constexpr int kTile = 16;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct WidthKnob {
  const char* name;
  int dp::DatapathConfig::*field;
  const char* doc;
};
// The DatapathConfig widths, for accuracy sweeps; DatapathConfig::validate() holds their ranges.
constexpr WidthKnob kWidths[] = {
    {"pos_frac_bits", &dp::DatapathConfig::pos_frac_bits, "sample position fraction bits"},
    {"weight_bits", &dp::DatapathConfig::weight_bits, "interpolation weight bits"},
    {"value_frac_bits", &dp::DatapathConfig::value_frac_bits, "interpolated value fraction bits"},
    {"lut_color_bits", &dp::DatapathConfig::lut_color_bits, "RGB bits per LUT entry"},
    {"lut_alpha_bits", &dp::DatapathConfig::lut_alpha_bits, "opacity bits per LUT entry"},
    {"acc_frac_bits", &dp::DatapathConfig::acc_frac_bits, "colour and opacity fraction bits"},
};

dp::DatapathConfig config_from(const ParamDict& params) {
  dp::DatapathConfig cfg;
  for (const WidthKnob& k : kWidths) cfg.*k.field = params.get_int(k.name);
  try {
    cfg.validate();
  } catch (const std::invalid_argument& e) {
    params.fail(e.what());
  }
  return cfg;
}

struct Totals : RayCounts {
  uint64_t hit_t_sum = 0;  // first-hit distances in 1/256 steps
  Totals& operator+=(const Totals& o) {
    RayCounts::operator+=(o);
    hit_t_sum += o.hit_t_sum;
    return *this;
  }
};

}  // namespace

std::vector<ParamSpec> ExactRenderer::params() {
  const dp::DatapathConfig defaults;
  std::vector<ParamSpec> specs;
  for (const WidthKnob& k : kWidths) {
    specs.push_back(int_param(k.name, defaults.*k.field, -kInf, kInf, k.doc));
  }
  specs.push_back(choice_param("memory", {"linear", "banked"},
                               "cells read from zero-padded linear copies of the device "
                               "memories, or from the 8 banks as the hardware addresses them; "
                               "same bits"));
  return specs;
}

ExactRenderer::ExactRenderer(const RendererOptions& options)
    : ExactRenderer(options, ParamDict("exact", params(), options.params)) {}

ExactRenderer::ExactRenderer(const RendererOptions& options, const ParamDict& params)
    : cfg_(config_from(params)),
      linear_(params.get_choice("memory") == "linear"),
      arena_(options.threads > 0 ? options.threads : tbb::task_arena::automatic),
      images_(cfg_, "exact") {
  params.report_unused();
}

void ExactRenderer::set_volume(std::shared_ptr<const Volume> volume) {
  images_.set_volume(std::move(volume));
}
void ExactRenderer::set_distance_field(std::shared_ptr<const DistanceField> field) {
  images_.set_distance_field(std::move(field));
}
void ExactRenderer::set_transfer_function(const TransferFunction& tf) {
  images_.set_transfer_function(tf);
}
void ExactRenderer::set_lighting(const Lighting& lighting) {
  images_.set_lighting(lighting);
}
void ExactRenderer::set_effects(const Effects& effects) {
  images_.set_effects(effects);
}

Frame ExactRenderer::render(const Camera& camera, int width, int height) {
  return render_rays(camera, width, height, nullptr);
}

Frame ExactRenderer::render_rays(const Camera& camera, int width, int height,
                                 std::vector<dp::RayResult>* rays) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!images_.volume()) throw std::logic_error("exact: render() called before set_volume()");
  images_.prepare(true);
  const LeapPlan& plan = images_.plan();
  const program::FrameProgram fp = program::compile_frame(
      *images_.volume(), camera, width, height, images_.effects(), images_.lighting(), plan, cfg_);
  const bool leap = plan.mode != LeapMode::kPure;
  dp::DeviceMemory mem = program::device_memory(images_.voxels(), leap ? &images_.ds() : nullptr,
                                                images_.lut(), images_.spec());
  if (linear_) {
    if (voxel_grid_.empty() || voxel_grid_version_ != images_.voxels_version()) {
      voxel_grid_ = dp::pad_banks(mem.voxel_banks, images_.voxels().dims);
      voxel_grid_version_ = images_.voxels_version();
    }
    mem.voxel_grid = &voxel_grid_;
    if (leap) {
      if (ds_grid_.empty() || ds_grid_version_ != images_.ds_version()) {
        ds_grid_ = dp::pad_banks(mem.ds_banks, images_.ds().dims);
        ds_grid_version_ = images_.ds_version();
      }
      mem.ds_grid = &ds_grid_;
    }
  }

  Frame frame;
  frame.image = Image(width, height);
  if (rays) rays->assign(size_t(width) * size_t(height), {});
  tbb::combinable<Totals> partial;
  arena_.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
        [&](const tbb::blocked_range2d<int>& r) {
          Totals& t = partial.local();
          for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
            for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
              const dp::RayResult ray = dp::trace_ray(fp.regs, cfg_, mem, uint16_t(x), uint16_t(y));
              uint8_t* px = frame.image.pixel(x, y);
              for (int c = 0; c < 4; ++c) px[c] = ray.rgba[c];
              t.add_ray(ray.iterations, ray.samples, ray.shaded, ray.leaps, ray.terminated,
                        ray.hit);
              if (ray.hit) t.hit_t_sum += ray.first_hit_t;
              if (rays) (*rays)[size_t(y) * size_t(width) + size_t(x)] = ray;
            }
          }
        },
        tbb::simple_partitioner());
  });
  Totals total;
  partial.combine_each([&](const Totals& t) { total += t; });

  FrameStats& st = frame.stats;
  describe_plan(st, name(), plan);
  st.counts() = total.counts();
  // Summed as integers first so the figure does not depend on the tiling or thread count.
  st.empty_vox_sum = double(total.hit_t_sum) / 256.0 * fp.step_mm / fp.mean_spacing_mm;
  st.counters["pos_frac_bits"] = cfg_.pos_frac_bits;
  st.counters["weight_bits"] = cfg_.weight_bits;
  st.counters["acc_frac_bits"] = cfg_.acc_frac_bits;
  st.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return frame;
}

}  // namespace leapcast::exact

namespace leapcast {

std::unique_ptr<Renderer> make_exact_renderer(const RendererOptions& options) {
  return std::make_unique<exact::ExactRenderer>(options);
}

std::vector<ParamSpec> exact_params() {
  return exact::ExactRenderer::params();
}

}  // namespace leapcast
