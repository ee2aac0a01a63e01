// leapcast view: an SDL2 window for guided navigation under the potential-field camera model.
#include <SDL2/SDL.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "commands.hpp"
#include "hud_font.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/nav/camera_body.hpp"
#include "leapcast/nav/centerline.hpp"
#include "nav_session.hpp"
#include "reading_panels.hpp"

namespace leapcast::app {
namespace {

// One scripted line: "key NAME FRAMES" holds a key, "press NAME" taps it, "drag DX DY FRAMES
// [X Y]" drags the mouse by (DX, DY) pixels over FRAMES frames from (X, Y) (default: the 3-D
// view's centre), "click X Y" clicks there, "shot PATH" writes a screenshot of that frame,
// "wait FRAMES", "quit". '#' comments.
struct ScriptStep {
  std::string op, key;
  int dx = 0, dy = 0, frames = 1;
  int x = -1, y = -1;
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
    else if (s.op == "drag") {
      ok = bool(ls >> s.dx >> s.dy >> s.frames);
      if (ok && ls >> s.x) ok = bool(ls >> s.y);
    } else if (s.op == "click")
      ok = bool(ls >> s.x >> s.y);
    else if (s.op == "shot")
      ok = bool(ls >> s.key);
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
  // The path of a "shot" step taken this tick, once.
  std::string take_shot() { return std::exchange(shot_, std::string()); }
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
      mx_ = cur_.x >= 0 ? cur_.x : w / 2;
      my_ = cur_.y >= 0 ? cur_.y : h / 2;
      push_mouse(SDL_MOUSEBUTTONDOWN, mx_, my_, 0, 0);
      remaining_ = cur_.frames;
    } else if (cur_.op == "click") {
      push_mouse(SDL_MOUSEBUTTONDOWN, cur_.x, cur_.y, 0, 0);
      push_mouse(SDL_MOUSEBUTTONUP, cur_.x, cur_.y, 0, 0);
    } else if (cur_.op == "shot") {
      shot_ = cur_.key;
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
  std::string shot_;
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
    "[ ]: TF threshold   ; ': TF width",
    "Drag in the TF panel: threshold, width",
    "Click a slice: move the camera there",
    "C: cleansing on/off",
    "P: screenshot   H: help   Esc: quit",
};

// Where the parts of the window are: the 3-D view, and in the reading layout the TF panel under
// it and the three slices beside it.
struct Layout {
  Layout(int w, int h, bool reading) {
    view = {0, 0, w, h};
    if (!reading) {
      width = w;
      height = h;
      return;
    }
    tf = {0, h, w, kTfPanelHeight};
    height = h + kTfPanelHeight;
    const int ph = height / 3;
    for (int k = 0; k < 3; ++k) slices[k] = {w, k * ph, ph, k == 2 ? height - 2 * ph : ph};
    width = w + ph;
  }
  static constexpr int kTfPanelHeight = 96;
  static constexpr SliceAxis kAxes[3] = {SliceAxis::kAxial, SliceAxis::kCoronal,
                                         SliceAxis::kSagittal};
  Rect view, tf, slices[3];
  int width = 0, height = 0;
};

// The Z-buffer comparator is not on every backend, so it is last in the cycle and left out where
// it is not supported.
constexpr LeapMode kModes[] = {LeapMode::kPure, LeapMode::kLossless, LeapMode::kPaper,
                               LeapMode::kZbuffer};

// The camera body at the centerline's first point, looking along it.
nav::BodyState start_of(const nav::Centerline& line) {
  nav::BodyState start;
  start.position = line.points_mm.front();
  start.forward = glm::normalize(line.points_mm[std::min<size_t>(5, line.points_mm.size() - 1)] -
                                 line.points_mm.front());
  start.up = std::fabs(start.forward.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  return start;
}

// The SDL window with its renderer and streaming texture. SDL must be initialised first.
class Window {
 public:
  Window(int w, int h) : w_(w) {
    win_ = SDL_CreateWindow("leapcast view", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, w, h,
                            0);
    if (!win_) throw InputError(std::string("SDL window: ") + SDL_GetError());
    sr_ = SDL_CreateRenderer(win_, -1, 0);
    if (!sr_) sr_ = SDL_CreateRenderer(win_, -1, SDL_RENDERER_SOFTWARE);
    if (!sr_) {
      const std::string error = SDL_GetError();
      SDL_DestroyWindow(win_);
      throw InputError("SDL renderer: " + error);
    }
    tex_ = SDL_CreateTexture(sr_, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING, w, h);
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  ~Window() {
    SDL_DestroyTexture(tex_);
    SDL_DestroyRenderer(sr_);
    SDL_DestroyWindow(win_);
  }
  void show(const Image& im) {
    SDL_UpdateTexture(tex_, nullptr, im.rgba.data(), w_ * 4);
    SDL_RenderClear(sr_);
    SDL_RenderCopy(sr_, tex_, nullptr, nullptr);
    SDL_RenderPresent(sr_);
  }

 private:
  int w_;
  SDL_Window* win_ = nullptr;
  SDL_Renderer* sr_ = nullptr;
  SDL_Texture* tex_ = nullptr;
};

// What the user controls, and the renderer the keys reconfigure.
struct ViewState {
  // `load` gives the scene's data with cleansing on or off (loading it the first time asked).
  ViewState(scene::Scene scene, std::function<const LoadedScene&(bool)> load, RendererOptions o,
            std::unique_ptr<Renderer> r, Layout l)
      : s(std::move(scene)),
        load_scene(std::move(load)),
        cleansed(s.cleanse.on),
        loaded(&load_scene(cleansed)),
        ro(std::move(o)),
        renderer(std::move(r)),
        layout(l),
        hist(hu_histogram(*loaded->volume)) {
    mode_i = int(std::find(std::begin(kModes), std::end(kModes), s.effects.leap) - kModes);
    if (mode_i >= mode_count()) mode_i = 1;
    for (size_t i = 0; i < tfs.size(); ++i)
      if (tfs[i] == s.transfer_function.name()) tf_i = i;
    set_base_tf(s.transfer_function);
    fx = s.effects;
    fx.leap = kModes[mode_i];
    fx.biopsy_reuse = true;  // TF switches at a standstill start rays at the last first hit
    configure();
  }

  int mode_count() const { return renderer->supports(Capability::kZbufferMethod) ? 4 : 3; }
  void configure() {
    renderer->set_volume(loaded->volume);
    renderer->set_distance_field(loaded->field);
    renderer->set_transfer_function(s.transfer_function);
    renderer->set_lighting(s.lighting);
    renderer->set_effects(fx);
  }
  void next_mode() {
    mode_i = (mode_i + 1) % mode_count();
    fx.leap = kModes[mode_i];
    renderer->set_effects(fx);
    message = "Leap mode " + to_string(fx.leap);
  }
  void next_tf() {
    tf_i = (tf_i + 1) % tfs.size();
    s.transfer_function = transfer_function_preset(tfs[tf_i]);
    set_base_tf(s.transfer_function);
    renderer->set_transfer_function(s.transfer_function);
    tf_changed = true;
    message = "TF " + tfs[tf_i];
  }
  // The TF the editor's ramp is applied to; a TF without a ramp (air-opaque) is not editable.
  void set_base_tf(const TransferFunction& tf) {
    base_tf = tf;
    try {
      ramp = ramp_of(tf);
      editable = true;
    } catch (const InputError&) {
      editable = false;
    }
  }
  // Moves the ramp's threshold and width by these many HU.
  void edit_ramp(double d_threshold, double d_width) {
    if (!editable) {
      message = "TF " + base_tf.name() + " has no opacity ramp to edit";
      return;
    }
    ramp.threshold_hu = std::clamp(ramp.threshold_hu + d_threshold, -1000.0, 2000.0);
    ramp.width_hu = std::clamp(ramp.width_hu + d_width, 1.0, 1000.0);
    s.transfer_function = with_ramp(base_tf, ramp);
    renderer->set_transfer_function(s.transfer_function);
    tf_changed = true;
    char m[120];
    std::snprintf(m, sizeof m, "TF threshold %.0f HU, width %.0f HU", ramp.threshold_hu,
                  ramp.width_hu);
    message = m;
  }
  // Cleansing on or off: the other volume and its Ds (loaded the first time), same camera.
  void toggle_cleansing() {
    cleansed = !cleansed;
    loaded = &load_scene(cleansed);
    configure();
    message = cleansed ? "Cleansing on: tagged fluid shown as air" : "Cleansing off: as scanned";
  }
  // After the frame that followed a TF change: what that change cost.
  void note_frame(const FrameStats& st) {
    if (!tf_changed) return;
    tf_changed = false;
    edit_frame_ms = st.ms;
    const auto cd = st.counters.find("cell_distance_ms");
    edit_rebuild_ms = cd != st.counters.end() ? cd->second : -1.0;
  }
  // Tries the next backend that can be created in this build.
  void next_backend() {
    for (size_t step = 1; step <= backends.size(); ++step) {
      const size_t cur =
          size_t(std::find(backends.begin(), backends.end(), renderer->name()) - backends.begin());
      const std::string next = backends[(cur + step) % backends.size()];
      try {
        renderer = make_renderer(next, ro);
        if (mode_i >= mode_count()) {
          mode_i = 1;
          fx.leap = kModes[mode_i];
        }
        configure();
        message = "Backend " + next;
        break;
      } catch (const std::exception&) {
        continue;
      }
    }
  }
  void key_down(SDL_Keycode k, bool* screenshot) {
    held.insert(k);
    if (k == SDLK_ESCAPE) quit = true;
    if (k == SDLK_h) help = !help;
    if (k == SDLK_p) *screenshot = true;
    if (k == SDLK_g) target = !target;
    if (k == SDLK_PLUS || k == SDLK_EQUALS || k == SDLK_KP_PLUS) speed = std::min(8.0, speed * 1.5);
    if (k == SDLK_MINUS || k == SDLK_KP_MINUS) speed = std::max(0.1, speed / 1.5);
    if (k == SDLK_l) next_mode();
    if (k == SDLK_t) next_tf();
    if (k == SDLK_b) next_backend();
    if (k == SDLK_LEFTBRACKET) edit_ramp(-10.0, 0.0);
    if (k == SDLK_RIGHTBRACKET) edit_ramp(10.0, 0.0);
    if (k == SDLK_SEMICOLON) edit_ramp(0.0, -10.0);
    if (k == SDLK_QUOTE) edit_ramp(0.0, 10.0);
    if (k == SDLK_c) toggle_cleansing();
    message_frames = 90;
  }
  // A press starts a drag of what it lands on: the TF panel, a slice (a click), or the view.
  void mouse_down(int x, int y) {
    if (layout.tf.contains(x, y)) {
      grab = Grab::kTf;
      return;
    }
    for (int k = 0; k < 3; ++k) {
      if (layout.slices[k].contains(x, y)) {
        grab = Grab::kSlice;
        slice_k = k;
        return;
      }
    }
    grab = Grab::kSteer;
  }
  void mouse_up(int x, int y, const Camera& cam) {
    if (grab == Grab::kSlice && layout.slices[slice_k].contains(x, y)) {
      move_to =
          slice_point(layout.slices[slice_k], *loaded->volume, Layout::kAxes[slice_k], cam, x, y);
      want_move = true;
    }
    grab = Grab::kNone;
    drag = glm::dvec2(0.0);
  }
  // Drains SDL's event queue (live and scripted input alike). A drag in the TF panel moves the
  // threshold by the HU under the pointer's move and widens the ramp as it goes up.
  void poll_events(bool* screenshot, const Camera& cam) {
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) quit = true;
      if (e.type == SDL_KEYUP) held.erase(e.key.keysym.sym);
      if (e.type == SDL_MOUSEBUTTONDOWN && e.button.button == SDL_BUTTON_LEFT)
        mouse_down(e.button.x, e.button.y);
      if (e.type == SDL_MOUSEBUTTONUP && e.button.button == SDL_BUTTON_LEFT)
        mouse_up(e.button.x, e.button.y, cam);
      if (e.type == SDL_MOUSEMOTION && grab == Grab::kSteer)
        drag += glm::dvec2(e.motion.xrel, e.motion.yrel);
      if (e.type == SDL_MOUSEMOTION && grab == Grab::kTf) {
        edit_ramp(e.motion.xrel * tf_panel_hu_per_px(layout.tf, hist), -4.0 * e.motion.yrel);
        message_frames = 90;
      }
      if (e.type == SDL_KEYDOWN) key_down(e.key.keysym.sym, screenshot);
    }
  }
  // The steering the held keys and the mouse drag ask for, in the camera's frame.
  glm::dvec3 steer(int w, int h) const {
    const auto has = [&](SDL_Keycode k) { return held.count(k) > 0; };
    glm::dvec3 out(0.0);
    out.z += (has(SDLK_w) || has(SDLK_UP)) - (has(SDLK_s) || has(SDLK_DOWN));
    out.x += (has(SDLK_d) || has(SDLK_RIGHT)) - (has(SDLK_a) || has(SDLK_LEFT));
    out.y += has(SDLK_q) - has(SDLK_e);
    if (grab == Grab::kSteer) out += glm::dvec3(drag.x, -drag.y, 0.0) / (0.25 * std::min(w, h));
    return out;
  }
  // The status lines, the last key's message, and the help or its hint.
  void draw_hud(Image& shown, const FrameStats& stats, double clearance) {
    char line1[200], line2[200];
    std::snprintf(line1, sizeof line1, "%s %s %s  %.1f ms  %.1f fps", stats.backend.c_str(),
                  stats.method.c_str(), s.transfer_function.name().c_str(), stats.ms,
                  stats.ms > 0 ? 1000.0 / stats.ms : 0.0);
    std::snprintf(line2, sizeof line2,
                  "leaps/ray %.1f  iterations/ray %.0f  clearance %.1f mm  speed %.1f%s",
                  stats.mean_leaps_per_ray(), stats.mean_iterations_per_ray(), clearance, speed,
                  target ? "  target pull" : "");
    char line3[200] = "";
    if (edit_frame_ms >= 0.0 && edit_rebuild_ms >= 0.0) {
      std::snprintf(line3, sizeof line3, "last TF change: frame %.0f ms, cell distance %.0f ms",
                    edit_frame_ms, edit_rebuild_ms);
    } else if (edit_frame_ms >= 0.0) {
      std::snprintf(line3, sizeof line3, "last TF change: frame %.0f ms", edit_frame_ms);
    }
    // The large font only where its widest line fits the view: a small window gets the small one.
    int widest = std::max({text_width(line1, 2), text_width(line2, 2), text_width(line3, 2)});
    if (help)
      for (const char* h : kHelp) widest = std::max(widest, text_width(h, 2) + 16);
    const int sc = widest + 16 <= shown.width ? 2 : 1, dy = 10 * sc;
    draw_text(shown, 8, 8, line1, sc);
    draw_text(shown, 8, 8 + dy, line2, sc);
    if (line3[0] != '\0') draw_text(shown, 8, 8 + 2 * dy, line3, sc);
    if (message_frames-- > 0 && !message.empty())
      draw_text(shown, 8, shown.height - 12 * sc, message, sc, 0xffff60);
    if (help) {
      for (size_t i = 0; i < std::size(kHelp); ++i)
        draw_text(shown, 8 + 8 * sc, 8 + 3 * dy + 2 * sc + int(i) * dy, kHelp[i], sc, 0x80ff80);
    } else if (text_width(line1, sc) + text_width("H: help", sc) + 24 <= shown.width) {
      draw_text(shown, shown.width - text_width("H: help", sc) - 8, 8, "H: help", sc);
    }
  }

  // The panels of the reading layout, drawn on the canvas beside and under the frame.
  void draw_panels(Image& canvas, const Camera& cam) const {
    if (layout.tf.w > 0) draw_tf_panel(canvas, layout.tf, hist, s.transfer_function);
    for (int k = 0; k < 3; ++k) {
      if (layout.slices[k].w > 0)
        draw_slice(canvas, layout.slices[k], *loaded->volume, Layout::kAxes[k], cam);
    }
  }

  enum class Grab { kNone, kSteer, kTf, kSlice };
  scene::Scene s;
  std::function<const LoadedScene&(bool)> load_scene;
  bool cleansed = false;
  const LoadedScene* loaded;
  RendererOptions ro;
  std::unique_ptr<Renderer> renderer;
  Layout layout;
  HuHistogram hist;
  TransferFunction base_tf;
  TfRamp ramp;
  bool editable = false, tf_changed = false, want_move = false;
  double edit_frame_ms = -1.0, edit_rebuild_ms = -1.0;
  glm::dvec3 move_to{0.0};
  Grab grab = Grab::kNone;
  int slice_k = 0;
  const std::vector<std::string> backends = renderer_names();
  const std::vector<std::string> tfs = transfer_function_preset_names();
  int mode_i = 0;
  size_t tf_i = 0;
  Effects fx;
  std::set<SDL_Keycode> held;
  glm::dvec2 drag{0.0};
  bool help = false, target = true, quit = false;
  double speed = 1.0;
  std::string message;
  int message_frames = 0;
};

// The time step of one frame: the clock's for live runs, a fixed step for scripted runs (so CI is
// reproducible) and after a stall.
double frame_step(std::chrono::steady_clock::time_point* last, bool scripted) {
  const auto now = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(now - *last).count();
  *last = now;
  return scripted || dt <= 0.0 || dt > 0.1 ? 1.0 / 30.0 : dt;
}

}  // namespace

int run_view(const ViewArgs& a) {
  // Set-up: the scene, its Ds, the centerline and the potential field the camera body moves in.
  scene::Scene s = scene::load_scene(a.scene);
  if (!a.backend.empty()) s.backend = a.backend;
  int w = 640, h = 480;
  if (!a.size.empty()) {
    const auto wh = parse_dims(a.size, 2, "--size");
    w = wh[0];
    h = wh[1];
  }
  if (a.layout != "reading" && a.layout != "plain")
    throw InputError("--layout: unknown layout '" + a.layout + "' (valid: reading, plain)");
  const Layout layout(w, h, a.layout == "reading");
  std::deque<ScriptStep> script;
  if (!a.script.empty()) script = load_script(a.script);
  RendererOptions ro;
  ro.threads = a.threads;
  auto renderer = make_renderer(s.backend, ro);

  Progress progress;
  // The scene's data as asked, and with cleansing the other way when the C key first wants it.
  std::optional<LoadedScene> scenes[2];
  scenes[s.cleanse.on] = load_nav_scene(s, progress, a.threads);
  const auto load = [&](bool cleansed) -> const LoadedScene& {
    if (!scenes[cleansed]) {
      scene::Scene other = s;
      other.cleanse.on = cleansed;
      scenes[cleansed] = load_nav_scene(other, progress, a.threads);
    }
    return *scenes[cleansed];
  };
  const LoadedScene& loaded = *scenes[s.cleanse.on];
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
  nav::CameraBody body(field, bp, start_of(line));

  if (SDL_Init(SDL_INIT_VIDEO) != 0) throw InputError(std::string("SDL: ") + SDL_GetError());
  struct SdlQuit {
    ~SdlQuit() { SDL_Quit(); }
  } sdl_quit;
  FrameStats stats;
  {
    Window window(layout.width, layout.height);
    ViewState st(s, load, ro, std::move(renderer), layout);
    ScriptPlayer player(std::move(script), a.script);
    int shots = 0;
    auto last = std::chrono::steady_clock::now();
    Image canvas(layout.width, layout.height);
    // Per frame: input, the body's step (or the move a slice click asked for), the frame with
    // its HUD and panels, the screenshot, the window.
    for (int frame = 0; !st.quit && (a.max_frames < 0 || frame < a.max_frames); ++frame) {
      player.tick(w, h);
      if (player.quit()) break;
      bool screenshot = frame == a.screenshot_at;
      std::string shot_path = player.take_shot();
      st.poll_events(&screenshot, body.camera(st.s.camera.fov_y_deg));
      if (st.want_move) {
        // Only to a point the collision-free camera may occupy: clear of the wall by more than
        // its clearance, in the camera body's own Ds.
        st.want_move = false;
        glm::dvec3 p;
        if (nearest_clear_point(*loaded.field, origin, st.move_to, bp.clearance_mm + 0.5, 30.0,
                                &p)) {
          body.mutable_state().position = p;
          body.mutable_state().velocity = glm::dvec3(0.0);
          body.mutable_state().omega = glm::dvec3(0.0);
          st.message = "Camera moved to the slice click";
        } else {
          st.message = "No room for the camera within 30 mm of that click";
        }
        st.message_frames = 90;
      }
      body.mutable_params().user_force = 60.0 * st.speed;
      body.mutable_params().max_speed_mm_s = 40.0 * st.speed;
      body.step(frame_step(&last, !a.script.empty()), st.steer(w, h), st.target);

      const Camera cam = body.camera(st.s.camera.fov_y_deg);
      Frame f = st.renderer->render(cam, w, h);
      stats = f.stats;
      st.note_frame(stats);
      for (uint8_t* p = f.image.rgba.data(); p < f.image.rgba.data() + f.image.rgba.size(); p += 4)
        p[3] = 255;
      st.draw_hud(f.image, stats, body.clearance());
      for (int y = 0; y < h; ++y)
        std::copy_n(f.image.pixel(0, y), size_t(w) * 4, canvas.pixel(0, y));
      st.draw_panels(canvas, cam);
      if (screenshot || !shot_path.empty()) {
        const std::string path = !shot_path.empty() ? shot_path
                                 : !a.screenshot.empty()
                                     ? a.screenshot
                                     : "screenshot_" + std::to_string(shots) + ".png";
        ++shots;
        imageio::write_image(canvas, path);
        std::printf("screenshot %s (frame %d)\n", path.c_str(), frame);
      }
      window.show(canvas);
    }
  }
  std::printf("view: last frame %.1f ms on %s\n", stats.ms, stats.backend.c_str());
  return 0;
}

}  // namespace leapcast::app
