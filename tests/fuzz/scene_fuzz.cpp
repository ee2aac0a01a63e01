// libFuzzer target: scene JSON text -> scene_from_json. Any problem must be an InputError (or a
// JSON syntax error, which parse() reports without throwing); anything else escaping is a bug.
#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "leapcast/scene/scene.hpp"
#include "leapcast/volume.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    (void)leapcast::scene::scene_from_json(j, "/nonexistent-fuzz-dir", "fuzz.json");
  } catch (const leapcast::InputError&) {
  }
  return 0;
}
