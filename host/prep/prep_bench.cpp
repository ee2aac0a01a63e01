// Times the preprocessing stages on paper-sized inputs: phantom generation, segmentation, the EDT
// and the camera, plus the chest CT if it is present. Each line gives wall time and the process
// CPU time (all threads), which shows the cost even when other jobs share the cores.
//   leapcast_prep_bench [data_dir]

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include <tbb/info.h>
#include <glm/common.hpp>

#include "leapcast/edt.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/prep/segment.hpp"

namespace {

// Runs f and returns "wall s (cpu s)".
template <typename F>
std::string timed(F&& f) {
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f s (cpu %.3f s)", wall, cpu);
  return buf;
}

void line(const std::string& what, const leapcast::Volume& v, const std::string& text) {
  std::printf("%-30s %dx%dx%d  %s\n", what.c_str(), v.dims.x, v.dims.y, v.dims.z, text.c_str());
}

void run(const std::string& name, const leapcast::Volume& v,
         const leapcast::prep::LumenOptions& lumen) {
  leapcast::prep::LumenSegmentation seg;
  const std::string t_seg = timed([&] { seg = leapcast::prep::segment_lumen(v, lumen); });
  line(name + ": segment", v,
       t_seg + ", " + std::to_string(seg.stats.voxels) + " lumen voxels, max HU " +
           std::to_string(seg.stats.max_hu));
  leapcast::DistanceField field;
  line(name + ": EDT", v, timed([&] { field = leapcast::prep::lumen_distance_field(v, seg); }));
  leapcast::Camera cam;
  const std::string t_cam =
      timed([&] { cam = leapcast::prep::suggest_camera(field, v.origin_mm); });
  const glm::ivec3 c = glm::ivec3(glm::round(v.index_of_world(cam.position)));
  char where[96];
  std::snprintf(where, sizeof where, ", at voxel %d %d %d, Ds %.1f mm", c.x, c.y, c.z,
                field.at(c.x, c.y, c.z));
  line(name + ": camera", v, t_cam + where);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::printf("threads: %d\n", tbb::info::default_concurrency());
    for (const std::string kind : {"pipe", "colon"}) {
      leapcast::prep::PhantomOptions o;
      o.kind = kind;
      leapcast::prep::Phantom p;
      const std::string t = timed([&] { p = leapcast::prep::make_phantom(o); });
      line("phantom " + kind, p.volume, t);
      run(kind, p.volume, {});
      if (kind != "colon") continue;
      // The EDT's other uses on this grid: a TF rebuild (every voxel up to -600 HU is empty
      // space, the air around the body included) and the densest case, one wall voxel.
      leapcast::DistanceField tf;
      line("colon: transparent-space EDT", p.volume,
           timed([&] { tf = leapcast::transparent_space_field(p.volume, -600); }));
      std::vector<uint8_t> inside(p.volume.voxel_count(), 1);
      inside[inside.size() / 2] = 0;
      std::vector<float> ds;
      line("EDT, one wall voxel", p.volume, timed([&] {
             ds = leapcast::euclidean_distance_mm(inside, p.volume.dims, p.volume.spacing_mm);
           }));
    }
    const std::filesystem::path chest =
        std::filesystem::path(argc > 1 ? argv[1] : LEAPCAST_DATA_DIR) / "chest_ct_dicom";
    if (!std::filesystem::is_directory(chest)) {
      std::printf("chest CT: not found at %s\n", chest.c_str());
      return 0;
    }
    leapcast::Volume v;
    line("chest CT read", v, timed([&] { v = leapcast::io::read_volume(chest.string()); }));
    run("chest airway (< -900)", v, leapcast::prep::airway_options());
    run("chest lungs (< -700)", v, {});
    leapcast::prep::LumenOptions lungs;
    lungs.threshold_hu = -500;
    run("chest lungs (< -500)", v, lungs);
  } catch (const leapcast::InputError& e) {
    std::fprintf(stderr, "leapcast_prep_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
