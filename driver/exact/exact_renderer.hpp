// The `exact` backend: the bit-exact fixed-point datapath (model/datapath) run as fast C++,
// threaded over image tiles with oneTBB.
#pragma once

#include <memory>
#include <vector>

#include <tbb/task_arena.h>

#include "leapcast/dp/address.hpp"
#include "leapcast/dp/config.hpp"
#include "leapcast/dp/trace.hpp"
#include "leapcast/params.hpp"
#include "leapcast/program/device_images.hpp"
#include "leapcast/program/frame_program.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast::exact {

// RendererOptions::params: see params() (docs/params.md lists them).
class ExactRenderer final : public Renderer {
 public:
  explicit ExactRenderer(const RendererOptions& options);

  std::string name() const override { return "exact"; }
  bool supports(Capability c) const override { return c == Capability::kFixedPoint; }
  void set_volume(std::shared_ptr<const Volume> volume) override;
  void set_distance_field(std::shared_ptr<const DistanceField> field) override;
  void set_transfer_function(const TransferFunction& tf) override;
  void set_lighting(const Lighting& lighting) override;
  void set_effects(const Effects& effects) override;
  Frame render(const Camera& camera, int width, int height) override;

  // As render(), also returning every ray's result (row-major), for tests and studies.
  Frame render_rays(const Camera& camera, int width, int height, std::vector<dp::RayResult>* rays);

  const dp::DatapathConfig& config() const { return cfg_; }
  static std::vector<ParamSpec> params();

 private:
  ExactRenderer(const RendererOptions& options, const ParamDict& params);
  dp::DatapathConfig cfg_;
  bool linear_ = true;
  tbb::task_arena arena_;
  program::DeviceImages images_;
  // The linear copies and the image versions they were made from.
  dp::PaddedGrid voxel_grid_, ds_grid_;
  uint64_t voxel_grid_version_ = 0, ds_grid_version_ = 0;
};

}  // namespace leapcast::exact
