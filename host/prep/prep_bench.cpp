// Times the preprocessing stages on paper-sized inputs: phantom generation, segmentation, the EDT
// and the camera, plus the chest CT if it is present. Prints one line per measurement.
//   leapcast_prep_bench [data_dir]

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <tbb/info.h>

#include "leapcast/edt.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/prep/segment.hpp"

namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double seconds(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void run(const std::string& name, const leapcast::Volume& v,
         const leapcast::prep::LumenOptions& lumen) {
  leapcast::prep::LumenSegmentation seg;
  const double t_seg = seconds([&] { seg = leapcast::prep::segment_lumen(v, lumen); });
  leapcast::DistanceField field;
  const double t_edt = seconds([&] { field = leapcast::prep::lumen_distance_field(v, seg); });
  leapcast::Camera cam;
  const double t_cam = seconds([&] { cam = leapcast::prep::suggest_camera(field, v.origin_mm); });
  std::printf(
      "%-28s %dx%dx%d  segment %.3f s  (%zu lumen voxels, max HU %d)  EDT %.3f s  camera %.3f s\n",
      name.c_str(), v.dims.x, v.dims.y, v.dims.z, t_seg, seg.stats.voxels, seg.stats.max_hu, t_edt,
      t_cam);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::printf("threads: %d\n", tbb::info::default_concurrency());
    for (const std::string kind : {"pipe", "colon"}) {
      leapcast::prep::PhantomOptions o;
      o.kind = kind;
      leapcast::prep::Phantom p;
      const double t = seconds([&] { p = leapcast::prep::make_phantom(o); });
      std::printf("%-28s %dx%dx%d  generated in %.3f s\n", ("phantom " + kind).c_str(),
                  p.volume.dims.x, p.volume.dims.y, p.volume.dims.z, t);
      run("prep " + kind, p.volume, {});
    }
    const std::filesystem::path chest =
        std::filesystem::path(argc > 1 ? argv[1] : LEAPCAST_DATA_DIR) / "chest_ct_dicom";
    if (std::filesystem::is_directory(chest)) {
      leapcast::Volume v;
      const double t = seconds([&] { v = leapcast::io::read_volume(chest.string()); });
      std::printf("%-28s %dx%dx%d  read in %.3f s\n", "chest CT", v.dims.x, v.dims.y, v.dims.z, t);
      run("chest airway (< -900)", v, leapcast::prep::airway_options());
      run("chest lungs+airway (< -700)", v, {});
      leapcast::prep::LumenOptions lungs;
      lungs.threshold_hu = -500;
      run("chest lungs+airway (< -500)", v, lungs);
    } else {
      std::printf("chest CT: not found at %s\n", chest.c_str());
    }
  } catch (const leapcast::InputError& e) {
    std::fprintf(stderr, "leapcast_prep_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
