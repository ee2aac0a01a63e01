#include "views.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "commands.hpp"

namespace leapcast::app {

Camera camera_on_path(const std::vector<glm::dvec3>& path, double f, double ahead_mm) {
  const size_t n = path.size();
  const size_t i = std::min(n - 2, size_t(std::clamp(f, 0.0, 1.0) * double(n - 1)));
  Camera c;
  c.position = path[i];
  double walked = 0.0;
  size_t j = i;
  while (j + 1 < n && walked < ahead_mm) {
    walked += glm::length(path[j + 1] - path[j]);
    ++j;
  }
  c.look_at = path[j];
  const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
  c.up = std::abs(fwd.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  c.fov_y_deg = 90.0;
  return c;
}

std::vector<NamedView> phantom_views(const std::string& kind, const prep::Phantom& ph) {
  if (kind == "pipe") return {{"pipe_down", ph.camera}};
  return {{"colon_a", camera_on_path(ph.lumen_path_mm, 0.15, 25.0)},
          {"colon_b", camera_on_path(ph.lumen_path_mm, 0.5, 25.0)},
          {"colon_c", camera_on_path(ph.lumen_path_mm, 0.8, 25.0)}};
}

PreparedPhantom prepare_phantom(const std::string& kind, bool half, int threads,
                                Progress& progress) {
  prep::PhantomOptions po;
  po.kind = kind;
  po.threads = threads;
  if (half) {
    const glm::ivec3 d = prep::default_phantom_dims(kind);
    po.dims = {d.x / 2, d.y / 2, d.z / 2};
  }
  PreparedPhantom out;
  progress.update("phantom " + kind, 0.0);
  out.phantom = prep::make_phantom(po);
  progress.finish("phantom " + kind);
  prep::PrepResult r = prep::prepare(out.phantom.volume, {}, [&](const std::string& s, double f) {
    progress.update(kind + " " + s, f);
  });
  progress.finish(kind + " prep");
  out.lumen = r.lumen;
  out.volume = std::make_shared<const Volume>(out.phantom.volume);
  out.field = std::make_shared<const DistanceField>(std::move(r.field));
  return out;
}

StudyPhantom study_phantom(const std::string& kind, bool full_size, int threads,
                           double noise_sigma_hu, const std::string& scanner_psf) {
  prep::PhantomOptions ph;
  ph.kind = kind;
  const glm::ivec3 d = prep::default_phantom_dims(kind);
  ph.dims = full_size ? d : glm::ivec3{d.x / 2, d.y / 2, d.z / 2};
  ph.threads = threads;
  if (noise_sigma_hu >= 0.0) ph.noise_sigma_hu = noise_sigma_hu;
  ph.scanner_psf_mm = parse_scanner_psf(scanner_psf);
  StudyPhantom out{prep::make_phantom(ph), {}};
  const std::vector<NamedView> views = phantom_views(kind, out.phantom);
  out.view = kind == "pipe" ? views.front() : views.at(1);
  return out;
}

}  // namespace leapcast::app
