#include "leapcast/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "leapcast/volume.hpp"

namespace leapcast::scene {
namespace {

using nlohmann::json;

json good() {
  return json::parse(R"({
    "volume": {"phantom": "pipe", "size": [64, 64, 32], "seed": 7},
    "camera": {"position": [16, 16, 5], "look_at": [16, 16, 30], "up": [0, 1, 0], "fov_deg": 80},
    "transfer_function": "wall",
    "effects": {"shading": "diffuse", "gradient": "cell", "early_termination": 0.9},
    "method": "pure", "step_mm": 0.5, "image": {"width": 32, "height": 24}, "backend": "software"
  })");
}

std::string error_of(const json& j) {
  try {
    scene_from_json(j, "", "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, ParsesEveryField) {
  const Scene s = scene_from_json(good(), "/data", "s.json");
  EXPECT_EQ(s.volume.phantom, "pipe");
  ASSERT_TRUE(s.volume.size.has_value());
  EXPECT_EQ(s.volume.size->z, 32);
  EXPECT_EQ(s.volume.seed, 7u);
  EXPECT_DOUBLE_EQ(s.camera.fov_y_deg, 80.0);
  EXPECT_EQ(s.effects.shading, Shading::kDiffuse);
  EXPECT_EQ(s.effects.gradient, Gradient::kCell);
  EXPECT_EQ(s.effects.leap, LeapMode::kPure);
  EXPECT_DOUBLE_EQ(s.effects.step_mm, 0.5);
  EXPECT_EQ(s.width, 32);
  EXPECT_EQ(s.height, 24);
  EXPECT_EQ(s.transfer_function.name(), "wall");
}

TEST(Scene, ReconstructionEffects) {
  json j = good();
  EXPECT_DOUBLE_EQ(scene_from_json(j, "", "s.json").effects.prefilter_mm, 0.0);
  EXPECT_FALSE(
      scene_to_json(scene_from_json(j, "", "s.json"), "")["effects"].contains("prefilter_mm"));
  j["effects"]["gradient"] = "sobel";
  j["effects"]["prefilter_mm"] = 0.5;
  const Scene s = scene_from_json(j, "", "s.json");
  EXPECT_EQ(s.effects.gradient, Gradient::kSobel);
  EXPECT_DOUBLE_EQ(s.effects.prefilter_mm, 0.5);
  const Scene back = scene_from_json(scene_to_json(s, ""), "", "s.json");
  EXPECT_EQ(back.effects.gradient, Gradient::kSobel);
  EXPECT_DOUBLE_EQ(back.effects.prefilter_mm, 0.5);
  j["effects"]["prefilter_mm"] = 7;
  EXPECT_NE(error_of(j).find("effects.prefilter_mm"), std::string::npos);
  j["effects"]["prefilter_mm"] = 0.5;
  EXPECT_FALSE(scene_to_json(s, "")["effects"].contains("resample_mm"));
  j["effects"]["resample_mm"] = 0.5;
  const Scene r = scene_from_json(j, "", "s.json");
  EXPECT_DOUBLE_EQ(r.effects.resample_mm, 0.5);
  EXPECT_DOUBLE_EQ(scene_from_json(scene_to_json(r, ""), "", "s.json").effects.resample_mm, 0.5);
  j["effects"]["resample_mm"] = 0.05;
  EXPECT_NE(error_of(j).find("effects.resample_mm"), std::string::npos);
}

TEST(Scene, CleansingIsOffUnlessAskedAndItsValuesAreChecked) {
  json j = good();
  EXPECT_FALSE(scene_from_json(j, "", "s.json").cleanse.on);
  EXPECT_FALSE(scene_to_json(scene_from_json(j, "", "s.json"), "")["effects"].contains("cleanse"));
  j["effects"]["cleanse"] = true;
  Scene s = scene_from_json(j, "", "s.json");
  EXPECT_TRUE(s.cleanse.on);
  EXPECT_EQ(s.cleanse.fluid_hu, 200);
  j["effects"]["cleanse"] = {{"fluid_hu", 300}, {"tissue_hu", 30}};
  s = scene_from_json(j, "", "s.json");
  const Scene back = scene_from_json(scene_to_json(s, ""), "", "s.json");
  EXPECT_TRUE(back.cleanse.on);
  EXPECT_EQ(back.cleanse.fluid_hu, 300);
  EXPECT_EQ(back.cleanse.tissue_hu, 30);
  j["effects"]["cleanse"] = {{"fluid_hu", 20}, {"tissue_hu", 30}};
  EXPECT_NE(error_of(j).find("effects.cleanse.fluid_hu"), std::string::npos) << error_of(j);
  j["effects"]["cleanse"] = {{"fluid", 300}};
  EXPECT_NE(error_of(j).find("fluid"), std::string::npos) << error_of(j);
  j["effects"]["cleanse"] = "yes";
  EXPECT_NE(error_of(j).find("effects.cleanse"), std::string::npos) << error_of(j);
}

TEST(Scene, RoundTripsThroughJson) {
  json j = good();
  j["transfer_function"] = {{"name", "mine"}, {"points", {{-500, 1, 0, 0, 0}, {0, 1, 1, 1, 0.5}}}};
  const Scene a = scene_from_json(j, "", "s.json");
  const Scene b = scene_from_json(scene_to_json(a, ""), "", "s2.json");
  EXPECT_EQ(scene_to_json(a, ""), scene_to_json(b, ""));
  EXPECT_EQ(b.transfer_function.points().size(), 2u);
  EXPECT_EQ(b.transfer_function.transparent_up_to(), -500);
}

TEST(Scene, RelativeVolumePathsResolveAgainstTheSceneFolder) {
  json j = good();
  j["volume"] = {{"path", "vol/colon.nrrd"}};
  EXPECT_EQ(scene_from_json(j, "/data/scenes", "s.json").volume.path,
            "/data/scenes/vol/colon.nrrd");
}

TEST(Scene, RejectsBadInputWithOneLineNamingTheField) {
  json j = good();
  j["camera"]["position"] = {1, "x", 3};
  EXPECT_NE(error_of(j).find("camera.position[1]"), std::string::npos);

  j = good();
  j["camera"]["look_at"] = j["camera"]["position"];
  EXPECT_NE(error_of(j).find("look_at equals position"), std::string::npos);

  j = good();
  j["method"] = "fast";
  EXPECT_NE(error_of(j).find("valid: pure, leap, paper"), std::string::npos);

  j = good();
  j["step_mm"] = 0.0;
  EXPECT_NE(error_of(j).find("step_mm"), std::string::npos);

  j = good();
  j["efects"] = json::object();
  EXPECT_NE(error_of(j).find("efects: unknown key"), std::string::npos);

  j = good();
  j["volume"]["phantom"] = "liver";
  EXPECT_NE(error_of(j).find("valid: colon, pipe"), std::string::npos);

  j = good();
  j["transfer_function"] = {{"points", {{0, 1, 0, 0, 0}, {-10, 1, 1, 1, 2}}}};
  EXPECT_NE(error_of(j).find("transfer function"), std::string::npos);

  j = good();
  j["image"]["width"] = 0;
  EXPECT_NE(error_of(j).find("image.width"), std::string::npos);
}

TEST(Scene, OrthographicCamera) {
  json j = good();
  j["camera"]["projection"] = "orthographic";
  j["camera"]["height_mm"] = 40.0;
  const Scene s = scene_from_json(j, "", "s.json");
  EXPECT_EQ(s.camera.projection, Projection::kOrthographic);
  EXPECT_DOUBLE_EQ(s.camera.ortho_height_mm, 40.0);
  const Scene b = scene_from_json(scene_to_json(s, ""), "", "s2.json");
  EXPECT_EQ(b.camera, s.camera);
  // A perspective scene is written as before, without the orthographic keys.
  EXPECT_FALSE(
      scene_to_json(scene_from_json(good(), "", "s.json"), "")["camera"].contains("projection"));

  for (const json& bad : {json(0.0), json(-2.0), json("wide")}) {
    j["camera"]["height_mm"] = bad;
    EXPECT_NE(error_of(j).find("camera.height_mm"), std::string::npos) << bad;
  }
  j["camera"]["height_mm"] = std::nan("");
  EXPECT_NE(error_of(j).find("camera.height_mm: must be finite"), std::string::npos);
  j["camera"].erase("height_mm");
  EXPECT_NE(error_of(j).find("camera.height_mm: missing"), std::string::npos);
  j = good();
  j["camera"]["height_mm"] = 40.0;
  EXPECT_NE(error_of(j).find("needs \"projection\""), std::string::npos);
  j["camera"]["projection"] = "fisheye";
  EXPECT_NE(error_of(j).find("valid: orthographic, perspective"), std::string::npos);
}

TEST(Scene, MissingCameraIsAnError) {
  json j = good();
  j.erase("camera");
  EXPECT_NE(error_of(j).find("camera: missing"), std::string::npos);
}

TEST(Scene, MissingFileAndBadJsonAreErrors) {
  EXPECT_THROW(load_scene("/nonexistent/scene.json"), InputError);
}

std::string text_error_of(const std::string& text) {
  try {
    scene_from_text(text, "", "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The good scene's text with one extra member spliced in after the opening brace of the object at
// `anchor`, so a key appears twice.
std::string with_member(const std::string& anchor, const std::string& member) {
  std::string text = good().dump();
  const size_t at = text.find(anchor);
  EXPECT_NE(at, std::string::npos) << anchor;
  text.insert(at + anchor.size(), member + ",");
  return text;
}

TEST(StrictJson, TheGoodSceneTextParses) {
  EXPECT_EQ(text_error_of(good().dump()), "");
  EXPECT_EQ(scene_from_text(good().dump(), "", "s.json").width, 32);
}

TEST(StrictJson, EveryDuplicateKeyIsRefusedNamingTheKeyAndTheFile) {
  // nlohmann's parser lets the last copy win; each of these used to parse.
  const std::pair<std::string, std::string> cases[] = {
      {with_member("{", R"("method":"leap")"), "s.json: method: duplicate key"},
      {with_member(R"("camera":{)", R"("fov_deg":10)"), "s.json: camera.fov_deg: duplicate key"},
      {with_member(R"("image":{)", R"("width":8)"), "s.json: image.width: duplicate key"},
      {with_member(R"("volume":{)", R"("seed":1)"), "s.json: volume.seed: duplicate key"},
      {R"({"a":[{"x":1},{"y":2,"y":3}]})", "s.json: a[1].y: duplicate key"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string e = text_error_of(text);
    EXPECT_NE(e.find(expected), std::string::npos) << text << " -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  // The same keys in different objects are not duplicates.
  EXPECT_EQ(text_error_of(R"({"a":{"x":1},"b":{"x":1}})").find("duplicate"), std::string::npos);
}

TEST(StrictJson, OutOfRangeNumbersNameTheFileAndTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("step_mm": 0.5)", R"("step_mm": 1e999)"},
      {R"("step_mm": 0.5)", R"("step_mm": -1e999)"},
      {R"("fov_deg": 80)", R"("fov_deg": 1e400)"},
      {R"("position": [16, 16, 5])", R"("position": [16, 1e999, 5])"},
  };
  const std::string expected[] = {"s.json: step_mm: the number 1e999 is out of range",
                                  "s.json: step_mm: the number -1e999 is out of range",
                                  "s.json: camera.fov_deg: the number 1e400 is out of range",
                                  "s.json: camera.position[1]: the number 1e999 is out of range"};
  const std::string base = R"({
    "volume": {"phantom": "pipe", "size": [64, 64, 32], "seed": 7},
    "camera": {"position": [16, 16, 5], "look_at": [16, 16, 30], "up": [0, 1, 0], "fov_deg": 80},
    "method": "pure", "step_mm": 0.5, "image": {"width": 32, "height": 24}, "backend": "software"
  })";
  for (size_t i = 0; i < std::size(cases); ++i) {
    std::string text = base;
    text.replace(text.find(cases[i].first), cases[i].first.size(), cases[i].second);
    EXPECT_EQ(text_error_of(text), expected[i]) << text;
  }
  EXPECT_NE(text_error_of("{\"volume\": ").find("s.json: not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace leapcast::scene
