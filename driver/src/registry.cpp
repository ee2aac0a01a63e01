#include "backends.hpp"

namespace leapcast {

const std::vector<BackendEntry>& backend_registry() {
  static const std::vector<BackendEntry> registry = {
      {"software", make_software_renderer, software_params},
      {"exact", make_exact_renderer, exact_params},
      {"reference", make_reference_renderer, reference_params},
#ifdef LEAPCAST_WITH_HW
      {"systemc", make_systemc_renderer, hw_backend_params},
      {"rtl", make_rtl_renderer, hw_backend_params},
#endif
  };
  return registry;
}

}  // namespace leapcast
