// FrameStats as JSON, the form `--stats FILE.json` writes.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "leapcast/stats.hpp"

namespace leapcast::app {

nlohmann::json stats_to_json(const FrameStats& s);

// A frame counter by name, 0 when the backend does not report it.
inline double counter(const FrameStats& s, const std::string& name) {
  const auto it = s.counters.find(name);
  return it == s.counters.end() ? 0.0 : it->second;
}

}  // namespace leapcast::app
