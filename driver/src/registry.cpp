#include "backends.hpp"

namespace leapcast {

const std::vector<BackendEntry>& backend_registry() {
  static const std::vector<BackendEntry> registry = {
      {"software", make_software_renderer},
      {"exact", make_exact_renderer},
  };
  return registry;
}

}  // namespace leapcast
