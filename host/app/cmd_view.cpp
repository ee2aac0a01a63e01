// leapcast view: an SDL2 window for guided navigation under the potential-field camera model.
#include <SDL2/SDL.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "hud_font.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/nav/camera_body.hpp"
#include "leapcast/nav/centerline.hpp"
#include "nav_session.hpp"

namespace leapcast::app {
namespace {

// One scripted line: "key NAME FRAMES" holds a key, "press NAME" taps it, "drag DX DY FRAMES"
// drags the mouse by (DX, DY) pixels over FRAMES frames, "wait FRAMES", "quit". '#' comments.
struct ScriptStep {
  std::string op, key;
  int dx = 0, dy = 0, frames = 1;
};

std::deque<ScriptStep> load_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open script");
  std::deque<ScriptStep> steps;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    line = line.substr(0, line.find('#'));
    std::istringstream ls(line);
    ScriptStep s;
    if (!(ls >> s.op)) continue;
    bool ok = true;
    if (s.op == "key")
      ok = bool(ls >> s.key >> s.frames);
    else if (s.op == "press")
      ok = bool(ls >> s.key);
    else if (s.op == "drag")
      ok = bool(ls >> s.dx >> s.dy >> s.frames);
    else if (s.op == "wait")
      ok = bool(ls >> s.frames);
    else if (s.op != "quit")
      ok = false;
    if (!ok || s.frames < 1) throw InputError(path + ":" + std::to_string(n) + ": bad script line");
    steps.push_back(s);
  }
  return steps;
}

SDL_Keycode key_of(const std::string& name, const std::string& where) {
  const SDL_Keycode k = SDL_GetKeyFromName(name.c_str());
  if (k == SDLK_UNKNOWN) throw InputError(where + ": unknown key '" + name + "'");
  return k;
}

void push_key(SDL_Keycode k, bool down) {
  SDL_Event e{};
  e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
  e.key.keysym.sym = k;
  e.key.state = down ? SDL_PRESSED : SDL_RELEASED;
  SDL_PushEvent(&e);
}

void push_mouse(int type, int x, int y, int dx, int dy) {
  SDL_Event e{};
  e.type = uint32_t(type);
  if (type == SDL_MOUSEMOTION) {
    e.motion.x = x;
    e.motion.y = y;
    e.motion.xrel = dx;
    e.motion.yrel = dy;
    e.motion.state = SDL_BUTTON_LMASK;
  } else {
    e.button.button = SDL_BUTTON_LEFT;
    e.button.x = x;
    e.button.y = y;
  }
  SDL_PushEvent(&e);
}

// Feeds the script into SDL's event queue one frame at a time, so scripted and live input take
// the same path.
class ScriptPlayer {
 public:
  ScriptPlayer(std::deque<ScriptStep> s, std::string where)
      : steps_(std::move(s)), where_(std::move(where)) {}
  bool quit() const { return quit_; }
  void tick(int w, int h) {
    if (remaining_ > 0) {
      if (cur_.op == "drag") {
        mx_ += cur_.dx / cur_.frames;
        my_ += cur_.dy / cur_.frames;
        push_mouse(SDL_MOUSEMOTION, mx_, my_, cur_.dx / cur_.frames, cur_.dy / cur_.frames);
      }
      if (--remaining_ > 0) return;
      if (cur_.op == "key") push_key(key_of(cur_.key, where_), false);
      if (cur_.op == "drag") push_mouse(SDL_MOUSEBUTTONUP, mx_, my_, 0, 0);
      return;
    }
    if (steps_.empty()) return;
    cur_ = steps_.front();
    steps_.pop_front();
    if (cur_.op == "quit") {
      quit_ = true;
    } else if (cur_.op == "press") {
      push_key(key_of(cur_.key, where_), true);
      push_key(key_of(cur_.key, where_), false);
    } else if (cur_.op == "key") {
      push_key(key_of(cur_.key, where_), true);
      remaining_ = cur_.frames;
    } else if (cur_.op == "drag") {
      mx_ = w / 2;
      my_ = h / 2;
      push_mouse(SDL_MOUSEBUTTONDOWN, mx_, my_, 0, 0);
      remaining_ = cur_.frames;
    } else {
      remaining_ = cur_.frames;
    }
  }

 private:
  std::deque<ScriptStep> steps_;
  std::string where_;
  ScriptStep cur_;
  int remaining_ = 0, mx_ = 0, my_ = 0;
  bool quit_ = false;
};

const char* kHelp[] = {
    "W/S or Up/Down: thrust forward/back",
    "A/D or Left/Right: steer left/right",
    "Q/E: steer up/down",
    "Mouse drag: steer",
    "+/-: speed",
    "G: target pull on/off",
    "B: backend   L: leap mode",
    "T: TF preset (wall, biopsy, ...)",
    "P: screenshot   H: help   Esc: quit",
};

}  // namespace

int run_view(const ViewArgs& a) {
  scene::Scene s = scene::load_scene(a.scene);
  if (!a.backend.empty()) s.backend = a.backend;
  int w = 640, h = 480;
  if (!a.size.empty()) {
    const auto wh = parse_dims(a.size, 2, "--size");
    w = wh[0];
    h = wh[1];
  }
  std::deque<ScriptStep> script;
  if (!a.script.empty()) script = load_script(a.script);
  RendererOptions ro;
  ro.threads = a.threads;
  auto renderer = make_renderer(s.backend, ro);

  Progress progress;
  const LoadedScene loaded = load_nav_scene(s, progress, a.threads);
  const glm::dvec3 origin = loaded.volume->origin_mm;
  nav::CenterlineOptions co;
  co.min_clearance_mm = 1.5;
  progress.update("centerline", 0.0);
  const nav::Centerline line = nav::extract_centerline(*loaded.field, origin, co);
  progress.finish("centerline");
  progress.update("potential field", 0.0);
  const nav::PotentialField field(loaded.field, origin, line.points_mm.back());
  progress.finish("potential field");

  nav::BodyParams bp;
  bp.clearance_mm = 1.5;
  nav::BodyState start;
  start.position = line.points_mm.front();
  start.forward = glm::normalize(line.points_mm[std::min<size_t>(5, line.points_mm.size() - 1)] -
                                 line.points_mm.front());
  start.up = std::fabs(start.forward.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  nav::CameraBody body(field, bp, start);

  if (SDL_Init(SDL_INIT_VIDEO) != 0) throw InputError(std::string("SDL: ") + SDL_GetError());
  struct SdlQuit {
    ~SdlQuit() { SDL_Quit(); }
  } sdl_quit;
  SDL_Window* win =
      SDL_CreateWindow("leapcast view", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, w, h, 0);
  if (!win) throw InputError(std::string("SDL window: ") + SDL_GetError());
  SDL_Renderer* sr = SDL_CreateRenderer(win, -1, 0);
  if (!sr) sr = SDL_CreateRenderer(win, -1, SDL_RENDERER_SOFTWARE);
  if (!sr) throw InputError(std::string("SDL renderer: ") + SDL_GetError());
  SDL_Texture* tex =
      SDL_CreateTexture(sr, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING, w, h);

  const std::vector<std::string> backends = renderer_names();
  const std::vector<std::string> tfs = transfer_function_preset_names();
  // The Z-buffer comparator is not on every backend, so it is last in the cycle and left out
  // where it is not supported.
  const LeapMode modes[] = {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper,
                            LeapMode::kZbuffer};
  const auto mode_count = [&] { return renderer->supports(Capability::kZbufferMethod) ? 4 : 3; };
  int mode_i = int(std::find(std::begin(modes), std::end(modes), s.effects.leap) - modes);
  if (mode_i >= mode_count()) mode_i = 1;
  size_t tf_i = 0;
  for (size_t i = 0; i < tfs.size(); ++i)
    if (tfs[i] == s.transfer_function.name()) tf_i = i;
  Effects fx = s.effects;
  fx.leap = modes[mode_i];
  fx.biopsy_reuse = true;  // TF switches at a standstill start rays at the last first hit
  auto configure = [&] {
    renderer->set_volume(loaded.volume);
    renderer->set_distance_field(loaded.field);
    renderer->set_transfer_function(s.transfer_function);
    renderer->set_lighting(s.lighting);
    renderer->set_effects(fx);
  };
  configure();

  ScriptPlayer player(std::move(script), a.script);
  std::set<SDL_Keycode> held;
  glm::dvec2 drag(0.0);
  bool dragging = false, help = false, target = true, quit = false;
  double speed = 1.0;
  std::string message;
  int message_frames = 0, shots = 0;
  auto last = std::chrono::steady_clock::now();
  Image shown(w, h);
  FrameStats stats;

  for (int frame = 0; !quit && (a.max_frames < 0 || frame < a.max_frames); ++frame) {
    player.tick(w, h);
    if (player.quit()) break;
    bool screenshot = frame == a.screenshot_at;
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) quit = true;
      if (e.type == SDL_KEYUP) held.erase(e.key.keysym.sym);
      if (e.type == SDL_MOUSEBUTTONDOWN && e.button.button == SDL_BUTTON_LEFT) dragging = true;
      if (e.type == SDL_MOUSEBUTTONUP && e.button.button == SDL_BUTTON_LEFT) {
        dragging = false;
        drag = glm::dvec2(0.0);
      }
      if (e.type == SDL_MOUSEMOTION && dragging) drag += glm::dvec2(e.motion.xrel, e.motion.yrel);
      if (e.type != SDL_KEYDOWN) continue;
      const SDL_Keycode k = e.key.keysym.sym;
      held.insert(k);
      if (k == SDLK_ESCAPE) quit = true;
      if (k == SDLK_h) help = !help;
      if (k == SDLK_p) screenshot = true;
      if (k == SDLK_g) target = !target;
      if (k == SDLK_PLUS || k == SDLK_EQUALS || k == SDLK_KP_PLUS)
        speed = std::min(8.0, speed * 1.5);
      if (k == SDLK_MINUS || k == SDLK_KP_MINUS) speed = std::max(0.1, speed / 1.5);
      if (k == SDLK_l) {
        mode_i = (mode_i + 1) % mode_count();
        fx.leap = modes[mode_i];
        renderer->set_effects(fx);
        message = "Leap mode " + to_string(fx.leap);
      }
      if (k == SDLK_t) {
        tf_i = (tf_i + 1) % tfs.size();
        s.transfer_function = transfer_function_preset(tfs[tf_i]);
        renderer->set_transfer_function(s.transfer_function);
        message = "TF " + tfs[tf_i];
      }
      if (k == SDLK_b) {
        // Try the next backend that can be created in this build.
        for (size_t step = 1; step <= backends.size(); ++step) {
          const size_t cur = size_t(std::find(backends.begin(), backends.end(), renderer->name()) -
                                    backends.begin());
          const std::string next = backends[(cur + step) % backends.size()];
          try {
            renderer = make_renderer(next, ro);
            if (mode_i >= mode_count()) {
              mode_i = 1;
              fx.leap = modes[mode_i];
            }
            configure();
            message = "Backend " + next;
            break;
          } catch (const std::exception&) {
            continue;
          }
        }
      }
      message_frames = 90;
    }
    const auto has = [&](SDL_Keycode k) { return held.count(k) > 0; };
    glm::dvec3 steer(0.0);
    steer.z += (has(SDLK_w) || has(SDLK_UP)) - (has(SDLK_s) || has(SDLK_DOWN));
    steer.x += (has(SDLK_d) || has(SDLK_RIGHT)) - (has(SDLK_a) || has(SDLK_LEFT));
    steer.y += has(SDLK_q) - has(SDLK_e);
    if (dragging) steer += glm::dvec3(drag.x, -drag.y, 0.0) / (0.25 * std::min(w, h));
    body.mutable_params().user_force = 60.0 * speed;
    body.mutable_params().max_speed_mm_s = 40.0 * speed;
    const auto now = std::chrono::steady_clock::now();
    double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    // Scripted runs use a fixed step so CI is reproducible; live runs follow the clock.
    if (!a.script.empty() || dt <= 0.0 || dt > 0.1) dt = 1.0 / 30.0;
    body.step(dt, steer, target);

    const Frame f = renderer->render(body.camera(s.camera.fov_y_deg), w, h);
    stats = f.stats;
    shown = f.image;
    for (uint8_t* p = shown.rgba.data(); p < shown.rgba.data() + shown.rgba.size(); p += 4)
      p[3] = 255;
    char line1[200], line2[200];
    std::snprintf(line1, sizeof line1, "%s %s %s  %.1f ms  %.1f fps", stats.backend.c_str(),
                  stats.method.c_str(), s.transfer_function.name().c_str(), stats.ms,
                  stats.ms > 0 ? 1000.0 / stats.ms : 0.0);
    std::snprintf(line2, sizeof line2,
                  "leaps/ray %.1f  iterations/ray %.0f  clearance %.1f mm  speed %.1f%s",
                  stats.mean_leaps_per_ray(), stats.mean_iterations_per_ray(), body.clearance(),
                  speed, target ? "  target pull" : "");
    draw_text(shown, 8, 8, line1, 2);
    draw_text(shown, 8, 28, line2, 2);
    if (message_frames-- > 0 && !message.empty()) draw_text(shown, 8, h - 24, message, 2, 0xffff60);
    if (help) {
      for (size_t i = 0; i < std::size(kHelp); ++i)
        draw_text(shown, 24, 60 + int(i) * 20, kHelp[i], 2, 0x80ff80);
    } else {
      draw_text(shown, w - text_width("H: help", 2) - 8, 8, "H: help", 2);
    }
    if (screenshot) {
      const std::string path =
          !a.screenshot.empty() ? a.screenshot : "screenshot_" + std::to_string(shots) + ".png";
      ++shots;
      imageio::write_image(shown, path);
      std::printf("screenshot %s (frame %d)\n", path.c_str(), frame);
    }
    SDL_UpdateTexture(tex, nullptr, shown.rgba.data(), w * 4);
    SDL_RenderClear(sr);
    SDL_RenderCopy(sr, tex, nullptr, nullptr);
    SDL_RenderPresent(sr);
  }
  SDL_DestroyTexture(tex);
  SDL_DestroyRenderer(sr);
  SDL_DestroyWindow(win);
  std::printf("view: last frame %.1f ms on %s\n", stats.ms, stats.backend.c_str());
  return 0;
}

}  // namespace leapcast::app
