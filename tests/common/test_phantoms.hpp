// The small prepared phantoms that whole-frame tests render: built once per test process and
// shared by every test in it, so each scene pays only for its frame.
#pragma once

#include <memory>
#include <string>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::testing {

struct Prepared {
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  Camera camera;  // the camera prep suggests
};

// "pipe" (96x96x48) or "colon" (160x160x128), seed 7, with its lumen field.
const Prepared& prepared_phantom(const std::string& kind);

// Camera changes that whole-frame scenes share. The suggested camera made orthographic, with an
// image this high:
void make_orthographic(Camera& c, double height_mm);
// VolumePro-like: orthographic from outside the volume, 5 mm before its first slice, looking
// along +z through its centre, the image 1.2 times as high as the volume.
void orthographic_from_outside(Camera& c, const Prepared& p);

// One software frame, 2 threads, size x size pixels, of `volume` with `field` and `effects`.
Frame render_software(const std::shared_ptr<const Volume>& volume,
                      const std::shared_ptr<const DistanceField>& field, const Camera& camera,
                      const Effects& effects, int size);

}  // namespace leapcast::testing
