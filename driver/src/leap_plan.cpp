// plan_leap() sits with the types, not with the factory: every backend calls it, and the factory
// links every backend, so keeping it here leaves the static libraries without a cycle.
#include <algorithm>
#include <cstdio>

#include "leapcast/edt.hpp"
#include "leapcast/renderer.hpp"

namespace leapcast {

namespace {

// How much of the lumen a lossless leap can start from. The margin grows with the voxel
// diagonal, so a lumen a few voxels wide (an airway at 3 mm spacing) may leave none.
std::string room_note(const FieldCheck& c) {
  const double share =
      c.lumen_voxels ? 100.0 * double(c.beyond_margin) / double(c.lumen_voxels) : 0.0;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "Ds exceeds the %.2f mm leap margin (1.5 voxel diagonals) at %.1f%% of %zu lumen "
                "voxels (largest Ds %.2f mm)",
                c.margin_mm, share, c.lumen_voxels, double(c.max_ds_mm));
  return buf;
}

}  // namespace

LeapPlan plan_leap(const Effects& effects, const TransferFunction& tf, const Volume& volume,
                   const std::shared_ptr<const DistanceField>& field, LeapCache* cache) {
  LeapPlan plan;
  // The Z-buffer comparator samples like pure from a per-ray start the backend finds itself.
  if (effects.leap == LeapMode::kPure || effects.leap == LeapMode::kZbuffer) {
    plan.status = "off";
    return plan;
  }
  const int clear_to = tf.transparent_up_to();
  std::string bad;
  // A field the TF cannot use is not checked: the check costs a pass over the volume. Its lumen
  // maximum is compared as the renderers see values, clamped to the 12-bit range.
  if (field && (field->dims != volume.dims ||
                std::clamp(field->lumen_max_hu, Volume::kMinHu, Volume::kMaxHu) <= clear_to)) {
    FieldCheck local;
    const FieldCheck* verdict = &local;
    if (cache && cache->checked == field) {
      verdict = &cache->verdict;
    } else {
      local = check_distance_field(*field, volume);
      plan.check_ms = local.ms;
      if (cache) {
        cache->checked = field;
        cache->verdict = local;
        ++cache->checks;
        verdict = &cache->verdict;
      }
    }
    if (verdict->ok) {
      plan.mode = effects.leap;
      plan.field = field;
      plan.status = effects.leap == LeapMode::kPaper ? "unchecked" : "valid";
      plan.note = room_note(*verdict);
      return plan;
    }
    bad = "distance field rejected: " + verdict->problem;
  }
  if (effects.invalid_leap == InvalidLeapPolicy::kRebuild && clear_to >= Volume::kMinHu) {
    std::shared_ptr<const DistanceField> local;
    std::shared_ptr<const DistanceField>& kept = cache ? cache->rebuilt : local;
    if (!kept || kept->lumen_max_hu != clear_to || kept->dims != volume.dims) {
      kept = std::make_shared<DistanceField>(transparent_space_field(volume, clear_to));
    }
    plan.field = kept;
    plan.mode = effects.leap;
    plan.status = bad.empty() ? "rebuilt" : "rebuilt-bad-field";
    plan.note = bad;
    return plan;
  }
  plan.status = bad.empty() ? "fallback-pure" : "fallback-bad-field";
  plan.note = bad;
  return plan;
}

void describe_plan(FrameStats& stats, const std::string& backend, const LeapPlan& plan) {
  stats.backend = backend;
  stats.method = to_string(plan.mode);
  stats.leap_status = plan.status;
  stats.leap_note = plan.note;
  stats.leap_check_ms = plan.check_ms;
}

}  // namespace leapcast
