#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/scene/scene.hpp"
#include "progress.hpp"
#include "session.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

int run_prep(const PrepArgs& a) {
  Progress progress;
  progress.update("read volume", 0.0);
  io::ReadOptions read;
  if (!a.rescale.empty()) read.rescale = io::parse_rescale(a.rescale, "--rescale");
  const Volume v = io::read_volume(a.volume, read);
  progress.finish("read volume");

  prep::PrepOptions opt;
  if (a.airway) opt.lumen = prep::airway_options();
  if (a.threshold_hu) opt.lumen.threshold_hu = *a.threshold_hu;
  if (!a.seed_voxel.empty()) {
    opt.lumen.seed = glm::ivec3(a.seed_voxel[0], a.seed_voxel[1], a.seed_voxel[2]);
  }
  const prep::CachePaths paths = prep::cache_paths(a.volume, a.out_dir);
  const fs::path ds(paths.distance_field);
  std::string stem = ds.filename().string();
  stem = stem.substr(0, stem.size() - std::string(".ds.nrrd").size());
  const std::string scene_path = (ds.parent_path() / (stem + ".scene.json")).string();
  // A failed prep (a bad seed, a full disk) leaves no folder or file that this run created.
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  for (const std::string& p :
       {paths.distance_field, paths.lumen_mask, paths.manifest, scene_path}) {
    outputs.add(p);
  }
  if (a.force) {
    std::error_code ec;
    fs::remove(paths.manifest, ec);
  }
  const auto t0 = std::chrono::steady_clock::now();
  prep::PrepResult r = prep::prepare_cached(
      a.volume, v, opt, a.out_dir, [&](const std::string& s, double f) { progress.update(s, f); });
  progress.finish("prep");
  if (!r.cache_note.empty()) std::fprintf(stderr, "leapcast: %s; rebuilt\n", r.cache_note.c_str());
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  scene::Scene s;
  s.volume.path = fs::absolute(a.volume).string();
  if (read.rescale) s.volume.rescale = glm::dvec2(read.rescale->slope, read.rescale->intercept);
  s.distance_field = fs::absolute(paths.distance_field).string();
  s.camera = r.camera;
  scene::save_scene(s, scene_path);
  outputs.keep();

  // The renderer's grids for this scene, so that its first render maps them instead of building
  // and writing them itself: beside the prep cache, in --out's folder too, where a render of the
  // scene looks for them (grid_cache_stem, from the scene's Ds).
  const std::string grids = grid_cache_stem(s.volume.path, false, v.hu.size(), s.distance_field);
  std::string grid_line;
  if (!grids.empty()) grid_line = write_prep_grid_cache(grids, v, r, s, progress);

  std::printf(
      "%s: %dx%dx%d, lumen %zu voxels (threshold %d HU, max %d HU), bbox %d..%d, %d..%d, %d..%d\n",
      a.volume.c_str(), v.dims.x, v.dims.y, v.dims.z, r.lumen.voxels, r.lumen.threshold_hu,
      r.lumen.max_hu, r.lumen.bbox_min.x, r.lumen.bbox_max.x, r.lumen.bbox_min.y,
      r.lumen.bbox_max.y, r.lumen.bbox_min.z, r.lumen.bbox_max.z);
  std::printf("prep %s in %.2f s: %s, %s\n", r.from_cache ? "reused from cache" : "computed", secs,
              paths.distance_field.c_str(), paths.lumen_mask.c_str());
  std::printf("scene: %s\n", scene_path.c_str());
  if (!grid_line.empty()) std::fputs(grid_line.c_str(), stdout);
  return 0;
}

}  // namespace leapcast::app
