// plan_leap() sits with the types, not with the factory: every backend calls it, and the factory
// links every backend, so keeping it here leaves the static libraries without a cycle.
#include "leapcast/edt.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast {

LeapPlan plan_leap(const Effects& effects, const TransferFunction& tf, const Volume& volume,
                   const std::shared_ptr<const DistanceField>& field,
                   std::shared_ptr<const DistanceField>* cache) {
  LeapPlan plan;
  // The Z-buffer comparator samples like pure from a per-ray start the backend finds itself.
  if (effects.leap == LeapMode::kPure || effects.leap == LeapMode::kZbuffer) {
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
