#include <chrono>
#include <cstdio>
#include <vector>

#include "commands.hpp"
#include "leapcast/image.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "session.hpp"
#include "stats_json.hpp"

namespace leapcast::app {

std::vector<int> parse_dims(const std::string& text, size_t count, const std::string& what) {
  std::vector<int> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t x = text.find('x', pos);
    const std::string part = text.substr(pos, x == std::string::npos ? std::string::npos : x - pos);
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || v <= 0) {
      throw InputError(what + ": expected " + std::to_string(count) +
                       " positive integers separated by 'x', got '" + text + "'");
    }
    out.push_back(v);
    if (x == std::string::npos) break;
    pos = x + 1;
  }
  if (out.size() != count) {
    throw InputError(what + ": expected " + std::to_string(count) + " sizes, got '" + text + "'");
  }
  return out;
}

RendererOptions renderer_options(int threads, const std::vector<std::string>& params) {
  RendererOptions o;
  o.threads = threads;
  for (const std::string& p : params) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--param: expected NAME=VALUE, got '" + p + "'");
    }
    o.params[p.substr(0, eq)] = p.substr(eq + 1);
  }
  return o;
}

int run_render(const RenderArgs& a) {
  scene::Scene s = scene::load_scene(a.scene);
  if (!a.backend.empty()) s.backend = a.backend;
  if (!a.rescale.empty()) {
    if (s.volume.path.empty()) throw InputError("--rescale: the scene's volume is a phantom");
    const io::ValueRescale r = io::parse_rescale(a.rescale, "--rescale");
    s.volume.rescale = glm::dvec2(r.slope, r.intercept);
  }
  if (!a.method.empty()) s.effects.leap = parse_leap_mode(a.method);
  if (!a.size.empty()) {
    const auto wh = parse_dims(a.size, 2, "--size");
    s.width = wh[0];
    s.height = wh[1];
  }
  if (!a.tf.empty()) s.transfer_function = transfer_function_preset(a.tf);
  if (a.step_mm) s.effects.step_mm = *a.step_mm;
  if (!a.shading.empty()) s.effects.shading = parse_shading(a.shading);
  s.effects.validate();
  if (s.width > kMaxImageSide || s.height > kMaxImageSide) {
    const std::string m = std::to_string(kMaxImageSide);
    throw InputError("--size: at most " + m + "x" + m);
  }
  if (a.frames < 1 || a.frames > 1000) throw InputError("--frames: must be in [1, 1000]");

  // Both outputs are checked before any work, and removed together if either cannot be written.
  io::OutputSet outputs;
  outputs.add(a.out);
  if (!a.stats.empty()) outputs.add(a.stats);
  // Create the backend before loading data so a wrong name fails fast.
  const RendererOptions options = renderer_options(a.threads, a.params);
  auto renderer = make_renderer(s.backend, options);
  // Where a one-shot render's time goes, from here to the image written (docs/performance.md).
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  auto t = Clock::now();
  Progress progress;
  const LoadedScene loaded = load_scene_data(s, progress, a.threads, /*need_field=*/false);
  const double load_ms = ms_since(t);
  t = Clock::now();
  configure_renderer(*renderer, loaded, options.params);
  const double configure_ms = ms_since(t);
  // Repeated frames let a benchmark time the steady state without the first frame's setup.
  Frame frame;
  FrameStats first;
  std::vector<double> frame_ms;
  for (int f = 0; f < a.frames; ++f) {
    frame = renderer->render(s.camera, s.width, s.height);
    frame_ms.push_back(frame.stats.ms);
    if (f == 0) first = frame.stats;
  }
  t = Clock::now();
  imageio::write_image(frame.image, a.out);
  const double write_ms = ms_since(t);
  auto j = stats_to_json(frame.stats);
  if (a.frames > 1) {
    j["frame_ms"] = frame_ms;
    j["first_frame"] = stats_to_json(first);  // the one that built the per-volume state
  }
  j["one_shot_ms"] = {{"load", load_ms},
                      {"configure", configure_ms},
                      {"first_frame", frame_ms.front()},
                      {"write_image", write_ms}};
  if (!a.stats.empty()) imageio::write_text_file(a.stats, j.dump(2) + "\n");
  outputs.keep();
  // An image or stats stream on stdout must not get the summary appended to it.
  const bool on_stdout =
      io::names_standard_output(a.out) || (!a.stats.empty() && io::names_standard_output(a.stats));
  std::fprintf(
      on_stdout ? stderr : stdout,
      "%s: %dx%d %s/%s (%s) %.1f ms, %.2f leaps/ray, %.1f iterations/ray, empty %.1f vox\n",
      a.out.c_str(), s.width, s.height, frame.stats.backend.c_str(), frame.stats.method.c_str(),
      frame.stats.leap_status.c_str(), frame.stats.ms, frame.stats.mean_leaps_per_ray(),
      frame.stats.mean_iterations_per_ray(), frame.stats.mean_empty_vox());
  return 0;
}

}  // namespace leapcast::app
