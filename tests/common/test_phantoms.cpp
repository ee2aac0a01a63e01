#include "test_phantoms.hpp"

#include <map>

#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prep.hpp"

namespace leapcast::testing {

const Prepared& prepared_phantom(const std::string& kind) {
  static std::map<std::string, Prepared> cache;
  auto it = cache.find(kind);
  if (it != cache.end()) return it->second;
  prep::PhantomOptions o;
  o.kind = kind;
  o.seed = 7;
  o.dims = kind == "pipe" ? glm::ivec3{96, 96, 48} : glm::ivec3{160, 160, 128};
  o.threads = 2;
  prep::Phantom p = prep::make_phantom(o);
  const prep::PrepResult pr = prep::prepare(p.volume);
  Prepared out;
  out.volume = std::make_shared<Volume>(std::move(p.volume));
  out.field = std::make_shared<DistanceField>(pr.field);
  out.camera = pr.camera;
  return cache.emplace(kind, std::move(out)).first->second;
}

void make_orthographic(Camera& c, double height_mm) {
  c.projection = Projection::kOrthographic;
  c.ortho_height_mm = height_mm;
}

void orthographic_from_outside(Camera& c, const Prepared& p) {
  const glm::dvec3 ext = glm::dvec3(p.volume->dims) * p.volume->spacing_mm;
  const glm::dvec3 centre = p.volume->origin_mm + ext * 0.5;
  c.position = {centre.x, centre.y, p.volume->origin_mm.z - 5.0};
  c.look_at = centre;
  c.up = {0.0, 1.0, 0.0};
  make_orthographic(c, 1.2 * ext.y);
}

Frame render_software(const std::shared_ptr<const Volume>& volume,
                      const std::shared_ptr<const DistanceField>& field, const Camera& camera,
                      const Effects& effects, int size) {
  RendererOptions ro;
  ro.threads = 2;
  auto r = make_renderer("software", ro);
  r->set_volume(volume);
  r->set_distance_field(field);
  r->set_effects(effects);
  return r->render(camera, size, size);
}

}  // namespace leapcast::testing
