#include "leapcast/renderer.hpp"

#include "backends.hpp"
#include "leapcast/edt.hpp"

namespace leapcast {

std::vector<std::string> renderer_names() {
  std::vector<std::string> names;
  for (const auto& b : backend_registry()) names.push_back(b.name);
  return names;
}

std::unique_ptr<Renderer> make_renderer(const std::string& name, const RendererOptions& options) {
  for (const auto& b : backend_registry()) {
    if (b.name == name) return b.make(options);
  }
  std::string valid;
  for (const auto& n : renderer_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw InputError("unknown backend '" + name + "' (valid: " + valid + ")");
}

LeapPlan plan_leap(const Effects& effects, const TransferFunction& tf, const Volume& volume,
                   const std::shared_ptr<const DistanceField>& field,
                   std::shared_ptr<const DistanceField>* cache) {
  LeapPlan plan;
  if (effects.leap == LeapMode::kPure) {
    plan.status = "off";
    return plan;
  }
  const int clear_to = tf.transparent_up_to();
  if (field && field->dims == volume.dims && field->lumen_max_hu <= clear_to) {
    plan.mode = effects.leap;
    plan.field = field;
    plan.status = effects.leap == LeapMode::kPaper ? "unchecked" : "valid";
    return plan;
  }
  if (effects.invalid_leap == InvalidLeapPolicy::kRebuild && clear_to >= Volume::kMinHu) {
    if (!cache || !*cache || (*cache)->lumen_max_hu != clear_to || (*cache)->dims != volume.dims) {
      auto rebuilt = std::make_shared<DistanceField>(transparent_space_field(volume, clear_to));
      if (cache) *cache = rebuilt;
      plan.field = rebuilt;
    } else {
      plan.field = *cache;
    }
    plan.mode = effects.leap;
    plan.status = "rebuilt";
    return plan;
  }
  plan.status = "fallback-pure";
  return plan;
}

}  // namespace leapcast
