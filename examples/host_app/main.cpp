// An outside host application: renders the same frames with every backend the installed
// leapcast package has, switching backend at runtime, and checks that the bit-exact ones agree.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <leapcast/edt.hpp>
#include <leapcast/renderer.hpp>

int main() try {
  using namespace leapcast;
  // A small phantom: an air-filled tube (radius 12 mm) in soft tissue, 1 mm voxels.
  auto volume = std::make_shared<Volume>();
  volume->dims = {40, 40, 48};
  volume->hu.resize(volume->voxel_count());
  std::vector<uint8_t> lumen(volume->voxel_count());
  for (int z = 0; z < 48; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        const double r = std::hypot(x - 19.5, y - 19.5 + 3.0 * std::sin(z / 8.0));
        const size_t i = volume->index(x, y, z);
        volume->hu[i] = r < 12.0 ? -1000 : 40;
        lumen[i] = r < 12.0;
      }
  // The lumen's distance field Ds lets the ray leap through the air, losslessly.
  auto field = std::make_shared<DistanceField>();
  field->dims = volume->dims;
  field->spacing_mm = volume->spacing_mm;
  field->ds_mm = euclidean_distance_mm(lumen, volume->dims, volume->spacing_mm);
  field->lumen_max_hu = -1000;

  // One renderer per backend, each given the scene once; only the camera changes per frame.
  std::map<std::string, std::unique_ptr<Renderer>> renderers;
  for (const std::string& name : renderer_names()) {
    auto r = make_renderer(name);
    r->set_volume(volume);
    r->set_distance_field(field);
    r->set_transfer_function(transfer_function_preset("wall"));
    r->set_lighting(Lighting{});
    r->set_effects(Effects{});
    renderers[name] = std::move(r);
  }

  int mismatches = 0;
  for (int frame = 0; frame < 3; ++frame) {
    Camera camera;
    camera.position = {19.5, 19.5, 4.0 + 6.0 * frame};
    camera.look_at = camera.position + glm::dvec3{0.0, 0.2, 1.0};
    camera.fov_y_deg = 80.0;
    std::map<std::string, Frame> frames;
    for (auto& [name, renderer] : renderers) {
      frames[name] = renderer->render(camera, 48, 40);
      const FrameStats& s = frames[name].stats;
      std::printf("frame %d %-9s %-5s %8.1f ms  %6llu samples  %5llu leaps\n", frame, name.c_str(),
                  s.method.c_str(), s.ms, static_cast<unsigned long long>(s.samples),
                  static_cast<unsigned long long>(s.leaps));
    }
    // exact, systemc and rtl run the same fixed-point datapath: their pixels must be identical.
    for (const char* name : {"systemc", "rtl"}) {
      if (!frames.count(name)) continue;
      if (frames[name].image.rgba != frames["exact"].image.rgba) {
        std::printf("frame %d: %s differs from exact\n", frame, name);
        ++mismatches;
      }
    }
  }
  std::printf("%s\n", mismatches ? "MISMATCH" : "bit-exact backends agree");
  return mismatches ? 1 : 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "host_app: %s\n", e.what());
  return 2;
}
