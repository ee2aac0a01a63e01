#include "leapcast/renderer.hpp"

#include "backends.hpp"

namespace leapcast {

std::vector<std::string> renderer_names() {
  std::vector<std::string> names;
  for (const auto& b : backend_registry()) names.push_back(b.name);
  return names;
}

namespace {

const BackendEntry& entry(const std::string& name) {
  for (const auto& b : backend_registry()) {
    if (b.name == name) return b;
  }
  std::string valid;
  for (const auto& n : renderer_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw InputError("unknown backend '" + name + "' (valid: " + valid + ")");
}

}  // namespace

std::vector<ParamSpec> renderer_params(const std::string& name) {
  return entry(name).params();
}

std::unique_ptr<Renderer> make_renderer(const std::string& name, const RendererOptions& options) {
  return entry(name).make(options);
}

}  // namespace leapcast
