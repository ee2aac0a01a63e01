// The `reference` backend: the ground truth the accuracy study measures every other backend
// against. It follows docs/rendering-model.md in double precision with nothing approximated
// that need not be: the TF is evaluated at the interpolated CT value (no 4096-entry table),
// opacity is corrected for its own, much finer step, specular uses pow(), every sample position
// is taken (no leaping) and rays run until their opacity is 1 to within 1e-9 (no early
// termination). It is slow by design.
#pragma once

#include <memory>
#include <string>

#include <tbb/task_arena.h>

#include "leapcast/params.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast::reference {

// RendererOptions::params: see params() (docs/params.md lists them).
class ReferenceRenderer final : public Renderer {
 public:
  explicit ReferenceRenderer(const RendererOptions& options);

  std::string name() const override { return "reference"; }
  bool supports(Capability) const override { return false; }
  void set_volume(std::shared_ptr<const Volume> volume) override;
  void set_distance_field(std::shared_ptr<const DistanceField> field) override;
  void set_transfer_function(const TransferFunction& tf) override;
  void set_lighting(const Lighting& lighting) override;
  void set_effects(const Effects& effects) override;
  Frame render(const Camera& camera, int width, int height) override;

  // The step it samples with for the current effects, in mm.
  double step_mm() const;
  static std::vector<ParamSpec> params();

 private:
  tbb::task_arena arena_;
  int oversample_ = 8;
  double fixed_step_mm_ = 0.0;  // > 0: params "step_mm"
  double stop_at_ = 1.0;        // params "early_termination"; 1: run until opaque
  std::shared_ptr<const Volume> volume_;
  TransferFunction tf_ = transfer_function_preset("wall");
  Lighting lighting_;
  Effects effects_;
};

}  // namespace leapcast::reference
