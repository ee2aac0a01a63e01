#include "leapcast/program/device_images.hpp"

namespace leapcast::program {

DeviceImages::DeviceImages(const dp::DatapathConfig& cfg, std::string who)
    : cfg_(cfg), who_(std::move(who)), spec_(compile_spec_lut(lighting_)) {}

void DeviceImages::set_volume(std::shared_ptr<const Volume> volume) {
  if (!volume) throw InputError(who_ + ": set_volume() needs a volume");
  voxels_ = compile_volume(*volume);
  volume_ = std::move(volume);
  ++vox_version_;
  leap_cache_ = LeapCache{};
  plan_dirty_ = true;
}

void DeviceImages::set_distance_field(std::shared_ptr<const DistanceField> field) {
  field_ = std::move(field);
  plan_dirty_ = true;
}

void DeviceImages::set_transfer_function(const TransferFunction& tf) {
  tf.validate();
  tf_ = tf;
  lut_dirty_ = true;
  plan_dirty_ = true;
}

void DeviceImages::set_lighting(const Lighting& lighting) {
  spec_ = compile_spec_lut(lighting);
  lighting_ = lighting;
  ++spec_version_;
}

void DeviceImages::set_effects(const Effects& effects) {
  effects.validate();
  if (effects.leap == LeapMode::kZbuffer) {
    throw InputError("method 'zbuffer' is implemented by the software backend only");
  }
  if (effects.gradient == Gradient::kSobel) {
    throw InputError(
        "gradient 'sobel' is software-only (the fixed-point datapath has central and cell)");
  }
  if (effects.step_mm != effects_.step_mm) lut_dirty_ = true;
  effects_ = effects;
  plan_dirty_ = true;
}

void DeviceImages::prepare(bool can_leap) {
  if (lut_dirty_) {
    lut_ = compile_lut(tf_, effects_.step_mm, cfg_);
    ++lut_version_;
    lut_dirty_ = false;
  }
  plan_.check_ms = 0.0;  // a kept plan checked nothing this frame
  if (plan_dirty_) {
    plan_ = plan_leap(effects_, tf_, *volume_, field_, &leap_cache_);
    if (plan_.mode != LeapMode::kPure && !can_leap) {
      plan_.mode = LeapMode::kPure;
      plan_.field = nullptr;
      plan_.status = "no-skip-unit";
    }
    if (plan_.mode != LeapMode::kPure && plan_.field.get() != ds_source_) {
      ds_ = compile_distance_field(*plan_.field);
      ds_source_ = plan_.field.get();
      ++ds_version_;
    }
    plan_dirty_ = false;
  }
}

}  // namespace leapcast::program
