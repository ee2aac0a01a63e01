// The scene file: everything one frame needs, as JSON. The schema is documented in docs/scene.md.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <glm/vec2.hpp>
#include <nlohmann/json_fwd.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/lighting.hpp"
#include "leapcast/transfer_function.hpp"

namespace leapcast::scene {

// Where the volume comes from: a file (DICOM folder, NIfTI, NRRD, MetaImage) or a generated
// phantom.
struct VolumeSource {
  std::string path;                // resolved against the scene file's folder; empty for a phantom
  std::string phantom;             // "pipe" or "colon"; empty for a file
  std::optional<glm::ivec3> size;  // phantom size in voxels (default: the paper's size)
  uint64_t seed = 1;
  // For a file in raw scanner units: HU = x * stored + y (x the slope, y the intercept), in place
  // of the file's own rescale. Only with a path.
  std::optional<glm::dvec2> rescale;
};

// Electronic cleansing at load time (prep::cleanse_volume): tagged fluid becomes air before Ds is
// built, so every backend renders the cleansed volume. Off by default.
struct Cleansing {
  bool on = false;
  int fluid_hu = 200;  // tagged fluid is at or above this
  int tissue_hu = 45;  // the wall under the fluid
};

struct Scene {
  VolumeSource volume;
  Cleansing cleanse;           // "effects.cleanse" in the file
  std::string distance_field;  // optional explicit Ds file; empty: prep's cache beside the volume
  Camera camera;
  TransferFunction transfer_function = transfer_function_preset("wall");
  Lighting lighting;
  Effects effects;  // includes method (effects.leap) and step (effects.step_mm)
  int width = 512;
  int height = 512;
  std::string backend = "software";
};

// Parses and validates; every problem is an InputError "FILE: field: what is wrong". Unknown keys
// are errors (a typo must not silently fall back to a default).
Scene load_scene(const std::string& path);
Scene scene_from_json(const nlohmann::json& j, const std::string& base_dir,
                      const std::string& what);
// Parses the text strictly (strict_json.hpp: a duplicate key or an out-of-range number is an
// error naming its key), then as scene_from_json.
Scene scene_from_text(std::string_view text, const std::string& base_dir, const std::string& what);

// Writes the scene with paths made relative to the scene file's folder where possible. Atomic.
void save_scene(const Scene& scene, const std::string& path);
nlohmann::json scene_to_json(const Scene& scene, const std::string& base_dir);

// A TF from JSON: a preset name, or {"name": ..., "points": [[hu, r, g, b, alpha], ...]}.
TransferFunction transfer_function_from_json(const nlohmann::json& j, const std::string& what);
nlohmann::json transfer_function_to_json(const TransferFunction& tf);

}  // namespace leapcast::scene
