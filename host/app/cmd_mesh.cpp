// leapcast mesh: the Marching Cubes surface the Z-buffer method starts its rays from, as a PLY
// file, and optionally its surface-shaded picture at the scene's camera (the paper's Fig. 2a/3a).
#include <chrono>
#include <cstdio>

#include <tbb/task_arena.h>

#include "commands.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/scene/scene.hpp"
#include "leapcast/surface.hpp"
#include "mesh_file.hpp"
#include "progress.hpp"
#include "session.hpp"

namespace leapcast::app {

int run_mesh(const MeshArgs& a) {
  scene::Scene s = scene::load_scene(a.scene);
  if (!a.tf.empty()) s.transfer_function = transfer_function_preset(a.tf);
  if (!a.size.empty()) {
    const auto wh = parse_dims(a.size, 2, "--size");
    s.width = wh[0];
    s.height = wh[1];
  }
  if (a.threads < 0) throw InputError("--threads: must be >= 0 (0 = all)");
  if (a.out.empty() && a.png.empty()) throw InputError("mesh: give -o (PLY) and/or --png");
  s.effects.leap = LeapMode::kPure;  // the surface needs no distance field
  Progress progress(a.quiet);
  const LoadedScene loaded = load_scene_data(s, progress, a.threads);
  const int tmax = s.transfer_function.transparent_up_to() - Volume::kMinHu;
  if (tmax < 0) throw InputError("mesh: the transfer function is transparent nowhere: no surface");
  tbb::task_arena arena(a.threads == 0 ? tbb::task_arena::automatic : a.threads);
  SurfaceMesh mesh;
  const auto t0 = std::chrono::steady_clock::now();
  arena.execute([&] { mesh = extract_surface(*loaded.volume, double(tmax) + 0.5); });
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // A PLY or PNG on stdout must hold only its own bytes.
  const bool on_stdout = (!a.out.empty() && io::names_standard_output(a.out)) ||
                         (!a.png.empty() && io::names_standard_output(a.png));
  std::fprintf(on_stdout ? stderr : stdout,
               "surface at 12-bit value %.1f (HU %.1f): %zu triangles, %zu vertices, %.1f ms\n",
               double(tmax) + 0.5, double(tmax) + 0.5 + Volume::kMinHu, mesh.triangles.size(),
               mesh.vertices.size(), ms);
  if (!a.out.empty()) imageio::write_text_file(a.out, mesh_ply(mesh));
  if (!a.png.empty()) {
    DepthImage depth;
    arena.execute([&] { depth = rasterise_depth(mesh, s.camera, s.width, s.height); });
    const TfPoint wall = s.transfer_function.points().back();
    const float rgb[3] = {float(wall.r), float(wall.g), float(wall.b)};
    imageio::write_image(shade_surface(mesh, depth, s.camera, s.lighting, rgb), a.png);
  }
  return 0;
}

}  // namespace leapcast::app
