#include "backends.hpp"

namespace leapcast {

const std::vector<BackendEntry>& backend_registry() {
  static const std::vector<BackendEntry> registry = {
      {"software", make_software_renderer},   {"exact", make_exact_renderer},
      {"reference", make_reference_renderer},
#ifdef LEAPCAST_WITH_HW
      {"systemc", make_systemc_renderer},     {"rtl", make_rtl_renderer},
#endif
  };
  return registry;
}

}  // namespace leapcast
