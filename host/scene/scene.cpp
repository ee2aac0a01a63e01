#include "leapcast/scene/scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "leapcast/image.hpp"
#include "leapcast/imageio/image_file.hpp"
#include "leapcast/scene/strict_json.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::scene {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Every accessor names the full key path so a bad scene gets a precise one-line error.
struct Ctx {
  std::string what;  // file name
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    throw InputError(what + ": " + key + ": " + msg);
  }
};

void only_keys(const Ctx& c, const json& j, const std::string& key,
               const std::set<std::string>& allowed) {
  if (!j.is_object()) c.fail(key, "must be an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!allowed.count(it.key())) {
      std::string valid;
      for (const auto& a : allowed) valid += (valid.empty() ? "" : ", ") + a;
      c.fail(key.empty() ? it.key() : key + "." + it.key(), "unknown key (valid: " + valid + ")");
    }
  }
}

double number(const Ctx& c, const json& j, const std::string& key) {
  if (!j.is_number()) c.fail(key, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) c.fail(key, "must be finite");
  return v;
}

double number_in(const Ctx& c, const json& j, const std::string& key, double lo, double hi) {
  const double v = number(c, j, key);
  if (v < lo || v > hi) {
    c.fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                    std::to_string(v));
  }
  return v;
}

int integer_in(const Ctx& c, const json& j, const std::string& key, int lo, int hi) {
  if (!j.is_number_integer()) c.fail(key, "must be an integer");
  const long long v = j.get<long long>();
  if (v < lo || v > hi) {
    c.fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                    std::to_string(v));
  }
  return int(v);
}

std::string text(const Ctx& c, const json& j, const std::string& key) {
  if (!j.is_string()) c.fail(key, "must be a string");
  return j.get<std::string>();
}

glm::dvec3 vec3(const Ctx& c, const json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) c.fail(key, "must be an array of 3 numbers");
  return {number(c, j[0], key + "[0]"), number(c, j[1], key + "[1]"), number(c, j[2], key + "[2]")};
}

json to_json(const glm::dvec3& v) {
  return json::array({v.x, v.y, v.z});
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
  return (fs::path(base_dir) / p).lexically_normal().string();
}

std::string relative_to(const std::string& base_dir, const std::string& p) {
  if (p.empty() || base_dir.empty()) return p;
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(p), fs::absolute(base_dir), ec);
  return ec || rel.empty() ? p : rel.string();
}

}  // namespace

TransferFunction transfer_function_from_json(const json& j, const std::string& what) {
  const Ctx c{what};
  if (j.is_string()) return transfer_function_preset(j.get<std::string>());
  only_keys(c, j, "transfer_function", {"name", "points"});
  const std::string name =
      j.contains("name") ? text(c, j["name"], "transfer_function.name") : std::string("custom");
  if (!j.contains("points") || !j["points"].is_array() || j["points"].empty()) {
    c.fail("transfer_function.points", "must be a non-empty array of [hu, r, g, b, alpha]");
  }
  std::vector<TfPoint> pts;
  for (size_t i = 0; i < j["points"].size(); ++i) {
    const json& p = j["points"][i];
    const std::string key = "transfer_function.points[" + std::to_string(i) + "]";
    if (!p.is_array() || p.size() != 5) c.fail(key, "must be [hu, r, g, b, alpha]");
    pts.push_back({number(c, p[0], key), number(c, p[1], key), number(c, p[2], key),
                   number(c, p[3], key), number(c, p[4], key)});
  }
  try {
    return TransferFunction(std::move(pts), name);
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
}

json transfer_function_to_json(const TransferFunction& tf) {
  if (tf.name() != "custom") {
    // A preset round-trips by name only if it is unchanged.
    try {
      const TransferFunction p = transfer_function_preset(tf.name());
      bool same = p.points().size() == tf.points().size();
      for (size_t i = 0; same && i < p.points().size(); ++i) {
        const TfPoint &a = p.points()[i], &b = tf.points()[i];
        same = a.hu == b.hu && a.r == b.r && a.g == b.g && a.b == b.b && a.alpha == b.alpha;
      }
      if (same) return tf.name();
    } catch (const InputError&) {
    }
  }
  json pts = json::array();
  for (const TfPoint& p : tf.points()) pts.push_back({p.hu, p.r, p.g, p.b, p.alpha});
  return {{"name", tf.name()}, {"points", pts}};
}

namespace {

// effects.cleanse: true/false, or an object of its values (which turns it on).
Cleansing parse_cleansing(const Ctx& c, const json& cl) {
  Cleansing out;
  if (cl.is_boolean()) {
    out.on = cl.get<bool>();
    return out;
  }
  if (!cl.is_object())
    c.fail("effects.cleanse", "must be true, false or {\"fluid_hu\": .., \"tissue_hu\": ..}");
  only_keys(c, cl, "effects.cleanse", {"fluid_hu", "tissue_hu"});
  out.on = true;
  if (cl.contains("fluid_hu"))
    out.fluid_hu = integer_in(c, cl["fluid_hu"], "effects.cleanse.fluid_hu", -1023, 3071);
  if (cl.contains("tissue_hu"))
    out.tissue_hu = integer_in(c, cl["tissue_hu"], "effects.cleanse.tissue_hu", -699, 3070);
  if (out.fluid_hu <= out.tissue_hu) {
    c.fail("effects.cleanse.fluid_hu",
           "must be above tissue_hu (" + std::to_string(out.tissue_hu) + ")");
  }
  return out;
}

// The "effects" object into the scene's effects (and its cleansing).
void parse_effects(const Ctx& c, const json& e, const std::string& what, Scene& s) {
  only_keys(c, e, "effects",
            {"shading", "gradient", "early_termination", "invalid_leap", "biopsy_reuse",
             "prefilter_mm", "resample_mm", "cleanse"});
  try {
    if (e.contains("shading"))
      s.effects.shading = parse_shading(text(c, e["shading"], "effects.shading"));
    if (e.contains("gradient")) {
      s.effects.gradient = parse_gradient(text(c, e["gradient"], "effects.gradient"));
    }
  } catch (const InputError& err) {
    throw InputError(what + ": effects: " + err.what());
  }
  if (e.contains("early_termination")) {
    s.effects.early_termination =
        number_in(c, e["early_termination"], "effects.early_termination", 1e-6, 1.0);
  }
  if (e.contains("prefilter_mm")) {
    s.effects.prefilter_mm = number_in(c, e["prefilter_mm"], "effects.prefilter_mm", 0, 5);
  }
  if (e.contains("resample_mm")) {
    s.effects.resample_mm = number_in(c, e["resample_mm"], "effects.resample_mm", 0, 5);
    if (s.effects.resample_mm > 0.0 && s.effects.resample_mm < 0.1)
      c.fail("effects.resample_mm", "must be 0 (off) or in [0.1, 5] mm");
  }
  if (e.contains("cleanse")) s.cleanse = parse_cleansing(c, e["cleanse"]);
  if (e.contains("invalid_leap")) {
    const std::string p = text(c, e["invalid_leap"], "effects.invalid_leap");
    if (p == "fallback")
      s.effects.invalid_leap = InvalidLeapPolicy::kFallback;
    else if (p == "rebuild")
      s.effects.invalid_leap = InvalidLeapPolicy::kRebuild;
    else
      c.fail("effects.invalid_leap", "unknown policy '" + p + "' (valid: fallback, rebuild)");
  }
  if (e.contains("biopsy_reuse")) {
    if (!e["biopsy_reuse"].is_boolean()) c.fail("effects.biopsy_reuse", "must be true or false");
    s.effects.biopsy_reuse = e["biopsy_reuse"].get<bool>();
  }
}

}  // namespace

Scene scene_from_json(const json& j, const std::string& base_dir, const std::string& what) {
  const Ctx c{what};
  only_keys(c, j, "",
            {"volume", "distance_field", "camera", "transfer_function", "lighting", "effects",
             "method", "step_mm", "image", "backend"});
  Scene s;
  if (!j.contains("volume")) c.fail("volume", "missing");
  const json& v = j["volume"];
  only_keys(c, v, "volume", {"path", "phantom", "size", "seed", "rescale"});
  if (v.contains("path") == v.contains("phantom")) {
    c.fail("volume", "give exactly one of \"path\" or \"phantom\"");
  }
  if (v.contains("path")) s.volume.path = resolve(base_dir, text(c, v["path"], "volume.path"));
  if (v.contains("phantom")) {
    s.volume.phantom = text(c, v["phantom"], "volume.phantom");
    if (s.volume.phantom != "pipe" && s.volume.phantom != "colon") {
      c.fail("volume.phantom", "unknown phantom '" + s.volume.phantom + "' (valid: colon, pipe)");
    }
  }
  if (v.contains("size")) {
    const json& sz = v["size"];
    if (!sz.is_array() || sz.size() != 3) c.fail("volume.size", "must be [x, y, z]");
    s.volume.size = glm::ivec3(integer_in(c, sz[0], "volume.size[0]", 8, 2048),
                               integer_in(c, sz[1], "volume.size[1]", 8, 2048),
                               integer_in(c, sz[2], "volume.size[2]", 8, 2048));
  }
  if (v.contains("seed")) {
    if (!v["seed"].is_number_unsigned()) c.fail("volume.seed", "must be a non-negative integer");
    s.volume.seed = v["seed"].get<uint64_t>();
  }
  if (v.contains("rescale")) {
    const json& r = v["rescale"];
    if (!v.contains("path")) c.fail("volume.rescale", "applies only to a volume file (path)");
    if (!r.is_array() || r.size() != 2) c.fail("volume.rescale", "must be [slope, intercept]");
    const double slope = number(c, r[0], "volume.rescale[0]");
    if (slope == 0.0) c.fail("volume.rescale[0]", "the slope must not be 0");
    s.volume.rescale = glm::dvec2(slope, number(c, r[1], "volume.rescale[1]"));
  }
  if (j.contains("distance_field")) {
    s.distance_field = resolve(base_dir, text(c, j["distance_field"], "distance_field"));
  }

  if (!j.contains("camera")) c.fail("camera", "missing");
  const json& cam = j["camera"];
  only_keys(c, cam, "camera", {"position", "look_at", "up", "fov_deg", "projection", "height_mm"});
  if (!cam.contains("position") || !cam.contains("look_at")) {
    c.fail("camera", "needs \"position\" and \"look_at\"");
  }
  s.camera.position = vec3(c, cam["position"], "camera.position");
  s.camera.look_at = vec3(c, cam["look_at"], "camera.look_at");
  if (cam.contains("up")) s.camera.up = vec3(c, cam["up"], "camera.up");
  if (cam.contains("fov_deg"))
    s.camera.fov_y_deg = number_in(c, cam["fov_deg"], "camera.fov_deg", 1, 179);
  if (cam.contains("projection")) {
    const std::string p = text(c, cam["projection"], "camera.projection");
    if (p == "orthographic") {
      s.camera.projection = Projection::kOrthographic;
    } else if (p != "perspective") {
      c.fail("camera.projection",
             "unknown projection '" + p + "' (valid: orthographic, perspective)");
    }
  }
  if (cam.contains("height_mm")) {
    if (s.camera.projection != Projection::kOrthographic) {
      c.fail("camera.height_mm", "needs \"projection\": \"orthographic\"");
    }
    s.camera.ortho_height_mm = number_in(c, cam["height_mm"], "camera.height_mm", 1e-3, 1e5);
  } else if (s.camera.projection == Projection::kOrthographic) {
    c.fail("camera.height_mm", "missing (an orthographic camera needs the view height in mm)");
  }
  try {
    s.camera.validate();
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }

  if (j.contains("transfer_function")) {
    s.transfer_function = transfer_function_from_json(j["transfer_function"], what);
  }
  if (j.contains("lighting")) {
    const json& l = j["lighting"];
    only_keys(c, l, "lighting", {"ambient", "diffuse", "specular", "shininess"});
    if (l.contains("ambient")) s.lighting.ambient = number(c, l["ambient"], "lighting.ambient");
    if (l.contains("diffuse")) s.lighting.diffuse = number(c, l["diffuse"], "lighting.diffuse");
    if (l.contains("specular")) {
      s.lighting.specular = number(c, l["specular"], "lighting.specular");
    }
    if (l.contains("shininess")) {
      s.lighting.shininess = number(c, l["shininess"], "lighting.shininess");
    }
    try {
      s.lighting.validate();
    } catch (const InputError& e) {
      throw InputError(what + ": " + e.what());
    }
  }
  if (j.contains("effects")) parse_effects(c, j["effects"], what, s);
  if (j.contains("method")) {
    try {
      s.effects.leap = parse_leap_mode(text(c, j["method"], "method"));
    } catch (const InputError& err) {
      throw InputError(what + ": method: " + err.what());
    }
  }
  if (j.contains("step_mm")) s.effects.step_mm = number_in(c, j["step_mm"], "step_mm", 0.01, 10.0);
  if (j.contains("image")) {
    const json& im = j["image"];
    only_keys(c, im, "image", {"width", "height"});
    if (im.contains("width")) s.width = integer_in(c, im["width"], "image.width", 1, kMaxImageSide);
    if (im.contains("height"))
      s.height = integer_in(c, im["height"], "image.height", 1, kMaxImageSide);
  }
  if (j.contains("backend")) s.backend = text(c, j["backend"], "backend");
  return s;
}

Scene scene_from_text(std::string_view text, const std::string& base_dir, const std::string& what) {
  return scene_from_json(parse_strict_json(text, what), base_dir, what);
}

Scene load_scene(const std::string& path) {
  std::error_code ec;
  // A scene is a small text file; a FIFO or device would block or never end.
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path + (fs::exists(path, ec) ? ": not a regular file" : ": no such file"));
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open scene file");
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) throw InputError(path + ": cannot read scene file");
  return scene_from_text(text.str(), fs::path(path).parent_path().string(), path);
}

json scene_to_json(const Scene& s, const std::string& base_dir) {
  json v;
  if (!s.volume.path.empty()) {
    v["path"] = relative_to(base_dir, s.volume.path);
    if (s.volume.rescale) v["rescale"] = {s.volume.rescale->x, s.volume.rescale->y};
  } else {
    v["phantom"] = s.volume.phantom;
    if (s.volume.size) v["size"] = {s.volume.size->x, s.volume.size->y, s.volume.size->z};
    v["seed"] = s.volume.seed;
  }
  json j;
  j["volume"] = v;
  if (!s.distance_field.empty()) j["distance_field"] = relative_to(base_dir, s.distance_field);
  j["camera"] = {{"position", to_json(s.camera.position)},
                 {"look_at", to_json(s.camera.look_at)},
                 {"up", to_json(s.camera.up)},
                 {"fov_deg", s.camera.fov_y_deg}};
  if (s.camera.projection == Projection::kOrthographic) {
    j["camera"]["projection"] = to_string(s.camera.projection);
    j["camera"]["height_mm"] = s.camera.ortho_height_mm;
  }
  j["transfer_function"] = transfer_function_to_json(s.transfer_function);
  j["lighting"] = {{"ambient", s.lighting.ambient},
                   {"diffuse", s.lighting.diffuse},
                   {"specular", s.lighting.specular},
                   {"shininess", s.lighting.shininess}};
  j["effects"] = {{"shading", to_string(s.effects.shading)},
                  {"gradient", to_string(s.effects.gradient)},
                  {"early_termination", s.effects.early_termination},
                  {"invalid_leap",
                   s.effects.invalid_leap == InvalidLeapPolicy::kRebuild ? "rebuild" : "fallback"},
                  {"biopsy_reuse", s.effects.biopsy_reuse}};
  // Written only when on, so scenes without it stay as they were.
  if (s.effects.prefilter_mm > 0.0) j["effects"]["prefilter_mm"] = s.effects.prefilter_mm;
  if (s.effects.resample_mm > 0.0) j["effects"]["resample_mm"] = s.effects.resample_mm;
  if (s.cleanse.on) {
    j["effects"]["cleanse"] = {{"fluid_hu", s.cleanse.fluid_hu},
                               {"tissue_hu", s.cleanse.tissue_hu}};
  }
  j["method"] = to_string(s.effects.leap);
  j["step_mm"] = s.effects.step_mm;
  j["image"] = {{"width", s.width}, {"height", s.height}};
  j["backend"] = s.backend;
  return j;
}

void save_scene(const Scene& scene, const std::string& path) {
  const std::string base = fs::path(path).parent_path().string();
  imageio::write_text_file(path, scene_to_json(scene, base).dump(2) + "\n");
}

}  // namespace leapcast::scene
