// FrameStats as JSON, the form `--stats FILE.json` writes.
#pragma once

#include <nlohmann/json.hpp>

#include "leapcast/stats.hpp"

namespace leapcast::app {

nlohmann::json stats_to_json(const FrameStats& s);

}  // namespace leapcast::app
