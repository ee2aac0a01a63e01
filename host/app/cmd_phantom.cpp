#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/memory_budget.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/scene/scene.hpp"
#include "progress.hpp"
#include "session.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

std::optional<glm::dvec3> parse_scanner_psf(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (text == "spacing") return glm::dvec3{0.0};
  const auto bad = [&text] {
    return InputError("--scanner-psf: expected 'spacing', one FWHM in (0, 10] mm or X,Y,Z, got '" +
                      text + "'");
  };
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double f = 0.0;
    try {
      f = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !(f > 0.0 && f <= 10.0)) throw bad();
    v.push_back(f);
  }
  if (v.size() == 1) return glm::dvec3{v[0]};
  if (v.size() != 3) throw bad();
  return glm::dvec3{v[0], v[1], v[2]};
}

int run_phantom(const PhantomArgs& a) {
  prep::PhantomOptions po;
  po.kind = a.kind;
  po.seed = a.seed;
  po.threads = a.threads;
  po.scanner_psf_mm = parse_scanner_psf(a.scanner_psf);
  if (!a.size.empty()) {
    const auto d = parse_dims(a.size, 3, "--size");
    po.dims = {d[0], d[1], d[2]};
  }
  const std::string vol_path = (fs::path(a.out_dir) / (a.kind + ".nrrd")).string();
  const std::string sidecar_path = (fs::path(a.out_dir) / (a.kind + ".json")).string();
  const std::string scene_path = (fs::path(a.out_dir) / "scene.json").string();
  if (a.prep) {
    const glm::ivec3 dims =
        po.dims != glm::ivec3{0, 0, 0} ? po.dims : prep::default_phantom_dims(a.kind);
    io::check_memory(io::grid_bytes(dims, 2.0 + prep::kPrepBytesPerVoxel),
                     "phantom " + a.kind + " " + std::to_string(dims.x) + "x" +
                         std::to_string(dims.y) + "x" + std::to_string(dims.z) + " with --prep");
  }
  // Everything this run creates goes if it fails: the folder, the volume, the fields, the scene.
  io::OutputSet outputs;
  outputs.folder(a.out_dir);
  outputs.add(vol_path);
  outputs.add(sidecar_path);
  outputs.add(scene_path);
  if (a.prep) {
    const prep::CachePaths cache = prep::cache_paths(vol_path, "");
    for (const std::string& p : {cache.distance_field, cache.lumen_mask, cache.manifest}) {
      outputs.add(p);
    }
  }
  Progress progress;
  progress.update("phantom " + a.kind, 0.0);
  const prep::Phantom ph = prep::make_phantom(po);
  progress.finish("phantom " + a.kind);

  progress.update("write volume", 0.0);
  io::write_volume(ph.volume, vol_path);
  progress.finish("write volume");
  imageio::write_text_file(sidecar_path, ph.sidecar.dump(2) + "\n");
  std::optional<prep::PrepResult> prepared;
  if (a.prep) {
    prepared = prep::prepare_cached(vol_path, ph.volume, {}, "",
                                    [&](const std::string& s, double f) { progress.update(s, f); });
    progress.finish("prep");
  }
  scene::Scene s;
  s.volume.path = fs::absolute(vol_path).string();
  s.camera = ph.camera;
  scene::save_scene(s, scene_path);
  outputs.keep();
  // As `leapcast prep` does: the first render of the scene maps its grids.
  std::string grid_line;
  if (prepared) {
    const std::string grids = grid_cache_stem(s.volume.path, false, ph.volume.hu.size());
    if (!grids.empty()) grid_line = write_prep_grid_cache(grids, ph.volume, *prepared, s, progress);
  }
  std::printf("wrote %s (%dx%dx%d), %s.json and %s\n", vol_path.c_str(), ph.volume.dims.x,
              ph.volume.dims.y, ph.volume.dims.z, a.kind.c_str(), scene_path.c_str());
  if (!grid_line.empty()) std::fputs(grid_line.c_str(), stdout);
  return 0;
}

}  // namespace leapcast::app
