// Standard views inside the phantoms, shared by the demo and the benchmark so both look at the
// same places.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <memory>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "progress.hpp"

namespace leapcast::app {

// A camera on a centre line at fraction f of its length, looking ahead_mm further along it.
Camera camera_on_path(const std::vector<glm::dvec3>& path, double f, double ahead_mm);

struct NamedView {
  std::string name;
  Camera camera;
};
// The pipe: looking down it from the suggested camera. The colon: three places along its path.
std::vector<NamedView> phantom_views(const std::string& kind, const prep::Phantom& phantom);

// A phantom generated and prepped (lumen, Ds), as the demo and the benchmark use it. `half`
// halves each grid dimension for quick runs.
struct PreparedPhantom {
  prep::Phantom phantom;
  prep::LumenStats lumen;
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
};
PreparedPhantom prepare_phantom(const std::string& kind, bool half, int threads,
                                Progress& progress);

// The image-quality study's phantom (half size unless `full_size`; noise_sigma_hu < 0 keeps the
// phantom's noise, scanner_psf as parse_scanner_psf takes it) and the view it is judged from.
struct StudyPhantom {
  prep::Phantom phantom;
  NamedView view;
};
StudyPhantom study_phantom(const std::string& kind, bool full_size, int threads,
                           double noise_sigma_hu, const std::string& scanner_psf);

}  // namespace leapcast::app
