// The Renderer API: the one interface every backend implements and every host program uses.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/image.hpp"
#include "leapcast/lighting.hpp"
#include "leapcast/params.hpp"
#include "leapcast/stats.hpp"
#include "leapcast/transfer_function.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {

struct Frame {
  Image image;
  FrameStats stats;
};

// Options a backend is created with. params carries backend-specific settings as text
// ("pipelines" = "4", "lanes" = "2", ...), checked against the backend's declarations
// (renderer_params(), leapcast/params.hpp); a backend rejects names it does not declare.
struct RendererOptions {
  int threads = 0;  // 0: all hardware threads
  std::map<std::string, std::string> params;
};

// What a backend can do beyond the common API, asked with Renderer::supports() instead of testing
// backend names.
enum class Capability {
  kZbufferMethod,  // LeapMode::kZbuffer, the paper's Marching Cubes comparator
  kFixedPoint,     // renders model/datapath's fixed-point bits (the same image on each such one)
  kDeviceModel,    // models the accelerator: cycle, stall and energy counters in FrameStats
};

// Implemented by each backend; called by host programs. State is set once and kept until it is
// set again, so a fly-through only sends a new camera per frame. Calls are not thread-safe: one
// host thread drives one Renderer (backends parallelise inside render()).
class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual std::string name() const = 0;
  virtual bool supports(Capability c) const = 0;

  // The volume to render. Required before render().
  virtual void set_volume(std::shared_ptr<const Volume> volume) = 0;
  // The lumen distance field Ds for leaping; optional (without one, leap scenes render pure and
  // say so, or rebuild a field if the effects ask for that).
  virtual void set_distance_field(std::shared_ptr<const DistanceField> field) = 0;
  virtual void set_transfer_function(const TransferFunction& tf) = 0;
  virtual void set_lighting(const Lighting& lighting) = 0;
  virtual void set_effects(const Effects& effects) = 0;
  // Optional: a path stem (the prep cache's <dir>/<name>) under which the backend may keep the
  // grids it derives from the volume and Ds as checked files that later processes map instead of
  // building (software: docs/preprocessing.md). `note` gets one line whenever a kept file is
  // rejected and rebuilt, or cannot be written. Call before set_volume(); an empty stem turns it
  // off. Backends without such grids ignore it.
  // `volume_key`, when not 0, is volume_content_key() (leapcast/content_hash.hpp) of the volume
  // the next set_volume() gets, which the caller computed already: it is not hashed again.
  virtual void set_grid_cache(const std::string& /*stem*/,
                              std::function<void(const std::string&)> /*note*/,
                              uint64_t /*volume_key*/) {}

  // Renders one frame. Throws InputError for an invalid camera or size, std::logic_error if no
  // volume was set.
  virtual Frame render(const Camera& camera, int width, int height) = 0;
};

// Creates a backend by name. An unknown name throws InputError listing the valid ones.
std::unique_ptr<Renderer> make_renderer(const std::string& name,
                                        const RendererOptions& options = {});
std::vector<std::string> renderer_names();
// The parameters backend `name` declares (throws InputError for an unknown backend).
std::vector<ParamSpec> renderer_params(const std::string& name);

// How a frame will leap, decided from the scene's effects, the field and the TF. Shared by all
// backends so they agree on when leaping is valid and what they report.
struct LeapPlan {
  LeapMode mode = LeapMode::kPure;  // the mode actually rendered
  std::shared_ptr<const DistanceField> field;
  // "off", "valid", "unchecked" (paper mode), "fallback-pure", "rebuilt", and when the field
  // failed check_distance_field(): "fallback-bad-field" or "rebuilt-bad-field".
  std::string status;
  // Why: the failed check's problem, or for a field in use how much of the lumen has room to leap
  // beyond the margin (a narrow lumen at coarse spacing may have none, so a valid leap leaps 0
  // times).
  std::string note;
  double check_ms = 0.0;  // time this plan spent checking the field (0 when the verdict was kept)
};

// What plan_leap() keeps between frames for one renderer. Reset it when the volume changes.
struct LeapCache {
  std::shared_ptr<const DistanceField> rebuilt;  // transparent_space_field() for one TF prefix
  // The last field checked and its verdict, so a field is checked once, not on every frame. The
  // pointer keeps the field alive, so no other field can take its address.
  std::shared_ptr<const DistanceField> checked;
  FieldCheck verdict;
  int checks = 0;  // fields checked so far
};

// Lossless leaping needs a field whose lumen_max_hu the TF keeps transparent and that passes
// check_distance_field() over the volume. When either fails, policy kFallback renders pure,
// kRebuild builds transparent_space_field() for the TF (kept in `cache`, keyed by the TF's
// transparent_up_to()). `cache` may be null (then nothing is kept).
LeapPlan plan_leap(const Effects& effects, const TransferFunction& tf, const Volume& volume,
                   const std::shared_ptr<const DistanceField>& field, LeapCache* cache);

// Fills the FrameStats fields every leaping backend reports the same way: the backend's name,
// the method rendered (plan.mode) and the plan's status, note and check time.
void describe_plan(FrameStats& stats, const std::string& backend, const LeapPlan& plan);

}  // namespace leapcast
