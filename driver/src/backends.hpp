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
  std::function<std::vector<ParamSpec>()> params;
};
const std::vector<BackendEntry>& backend_registry();

std::unique_ptr<Renderer> make_software_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_exact_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_reference_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_systemc_renderer(const RendererOptions& options);
std::unique_ptr<Renderer> make_rtl_renderer(const RendererOptions& options);

std::vector<ParamSpec> software_params();
std::vector<ParamSpec> exact_params();
std::vector<ParamSpec> reference_params();
std::vector<ParamSpec> hw_backend_params();  // systemc and rtl

}  // namespace leapcast
