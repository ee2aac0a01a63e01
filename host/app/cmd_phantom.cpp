#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/scene/scene.hpp"
#include "progress.hpp"

namespace leapcast::app {

namespace fs = std::filesystem;

int run_phantom(const PhantomArgs& a) {
  prep::PhantomOptions po;
  po.kind = a.kind;
  po.seed = a.seed;
  po.threads = a.threads;
  if (!a.size.empty()) {
    const auto d = parse_dims(a.size, 3, "--size");
    po.dims = {d[0], d[1], d[2]};
  }
  Progress progress;
  progress.update("phantom " + a.kind, 0.0);
  const prep::Phantom ph = prep::make_phantom(po);
  progress.finish("phantom " + a.kind);

  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) throw InputError(a.out_dir + ": cannot create folder: " + ec.message());
  const std::string vol_path = (fs::path(a.out_dir) / (a.kind + ".nrrd")).string();
  progress.update("write volume", 0.0);
  io::write_volume(ph.volume, vol_path);
  progress.finish("write volume");
  imageio::write_text_file((fs::path(a.out_dir) / (a.kind + ".json")).string(),
                           ph.sidecar.dump(2) + "\n");
  if (a.prep) {
    prep::prepare_cached(vol_path, ph.volume, {}, "",
                         [&](const std::string& s, double f) { progress.update(s, f); });
    progress.finish("prep");
  }
  scene::Scene s;
  s.volume.path = fs::absolute(vol_path).string();
  s.camera = ph.camera;
  const std::string scene_path = (fs::path(a.out_dir) / "scene.json").string();
  scene::save_scene(s, scene_path);
  std::printf("wrote %s (%dx%dx%d), %s.json and %s\n", vol_path.c_str(), ph.volume.dims.x,
              ph.volume.dims.y, ph.volume.dims.z, a.kind.c_str(), scene_path.c_str());
  return 0;
}

}  // namespace leapcast::app
