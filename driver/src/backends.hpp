// The list of backends compiled into this build. Each backend library provides one make_*
// function; the factory in renderer.cpp is the only place that names them all.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "leapcast/renderer.hpp"

namespace leapcast {

struct BackendEntry {
  std::string name;
  std::function<std::unique_ptr<Renderer>(const RendererOptions&)> make;
};
const std::vector<BackendEntry>& backend_registry();

std::unique_ptr<Renderer> make_software_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_exact_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_reference_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_systemc_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_rtl_renderer(const RendererOptions& options);

}  // namespace leapcast
