// Scenes built to break renderers, and the checks every backend must pass on them: shared by the
// hard-case suite and the random-scene property tests.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "leapcast/renderer.hpp"

namespace leapcast::hardcases {

constexpr int16_t kAir = -1000;
constexpr int16_t kTissue = 100;

// A volume of air with a per-voxel predicate for tissue, and its lumen field (air voxels below
// -700 HU, the prep threshold).
struct World {
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
};
World make_world(glm::ivec3 dims, glm::dvec3 spacing,
                 const std::function<int16_t(int, int, int)>& hu);
std::shared_ptr<const DistanceField> lumen_field(const Volume& volume);

// Air inside a closed box whose shell is `shell` voxels thick.
World closed_box(glm::ivec3 dims, glm::dvec3 spacing, int shell);
// Air above a tissue half-space filling z >= wall_z.
World floor_slab(glm::ivec3 dims, glm::dvec3 spacing, int wall_z);

struct Case {
  std::string name;
  World world;
  Camera camera;
  std::string tf = "wall";
  std::optional<TransferFunction> custom_tf;
  Effects effects;
  int width = 16, height = 16;
  int hw_size = 16;  // image side on the simulators (systemc, rtl)
};

// The proven per-ray iteration bound for the support box of `volume` at `step_mm`: a ray's
// positions inside the open box lie on a chord no longer than the box diagonal L, and a chord
// holds at most floor(L / step) + 1 grid positions; every iteration (leap or sample) consumes at
// least one of them, and the paper's off-grid leaps advance by at least one step.
uint64_t iteration_bound(const Volume& volume, double step_mm);

// The backends to check: every name in renderer_names(), with rtl dropped when its Verilated
// units are not built in.
std::vector<std::string> backends();
bool is_fixed_point(const std::string& backend);

struct Rendered {
  Frame frame;
  std::vector<uint32_t> ray_iterations;  // per ray, when the backend exposes them
};
Rendered render(const std::string& backend, const Case& c, LeapMode mode);

// Renders the case on every backend in pure, lossless-leap and paper mode and checks: finite
// stats, no non-finite pixel, the iteration bound (in total and per ray), lossless == pure (image
// and, per ray, leap iterations <= pure), and exact == systemc == rtl (images and counters).
// Uses gtest assertions; `where` prefixes every message (a seed, for replay); a non-empty `only`
// restricts the backends.
void check_case(const Case& c, const std::string& where = "",
                const std::vector<std::string>& only = {});

}  // namespace leapcast::hardcases
