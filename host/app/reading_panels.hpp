// The reading layout of `leapcast view`: the TF editor over the volume's HU histogram, and the
// axial, coronal and sagittal slices through the camera with its position and view cone. Pure
// drawing and mapping functions, so the tests can check them without a window.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/image.hpp"
#include "leapcast/transfer_function.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::app {

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
  bool contains(int px, int py) const { return px >= x && py >= y && px < x + w && py < y + h; }
};

// Voxel counts per HU bin over [lo_hu, hi_hu); values outside go to the end bins.
struct HuHistogram {
  int lo_hu = -1024, hi_hu = 1500;
  std::vector<uint64_t> counts;
  double bin_hu() const { return double(hi_hu - lo_hu) / double(counts.size()); }
};
HuHistogram hu_histogram(const Volume& v, int lo_hu = -1024, int hi_hu = 1500, int bins = 256);

// The opacity ramp a TF editor drags: the TF's first rise from transparent, from threshold -
// width / 2 to threshold + width / 2.
struct TfRamp {
  double threshold_hu = 0.0, width_hu = 1.0;
};
// Throws InputError when the TF has no transparent point followed by a visible one.
TfRamp ramp_of(const TransferFunction& tf);
// The TF with its ramp moved to `ramp` (width at least 1 HU): the points below the ramp move with
// its start, those above with its end, so the TF keeps its shape. Named "<name> (edited)".
TransferFunction with_ramp(const TransferFunction& base, TfRamp ramp);

// The TF panel: histogram bars (log counts), the TF's colour along the bottom and its opacity as a
// curve, and the ramp's threshold as a vertical line.
void draw_tf_panel(Image& canvas, Rect r, const HuHistogram& hist, const TransferFunction& tf);
// The HU under panel column px, and the HU span of one panel pixel.
double tf_panel_hu(Rect r, const HuHistogram& hist, int px);
double tf_panel_hu_per_px(Rect r, const HuHistogram& hist);

// Slices through the camera position, normal to z (axial), y (coronal) or x (sagittal), drawn
// with a CT window (level -300, width 1600 HU, so air is black and fluid and bone white), the
// camera as a dot and its view cone as two lines.
enum class SliceAxis { kAxial, kCoronal, kSagittal };
void draw_slice(Image& canvas, Rect r, const Volume& v, SliceAxis axis, const Camera& cam);
// The world point under panel pixel (px, py), on the slice's plane through the camera.
glm::dvec3 slice_point(Rect r, const Volume& v, SliceAxis axis, const Camera& cam, int px, int py);

// Where the camera goes for a click at `world`: the lumen voxel centre nearest to it with Ds of at
// least clearance_mm, searched within radius_mm; false if there is none.
bool nearest_clear_point(const DistanceField& f, glm::dvec3 origin_mm, glm::dvec3 world,
                         double clearance_mm, double radius_mm, glm::dvec3* out);

}  // namespace leapcast::app
