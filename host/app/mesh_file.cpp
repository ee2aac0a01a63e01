#include "mesh_file.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>

namespace leapcast::app {

std::string mesh_ply(const SurfaceMesh& m) {
  std::ostringstream o;
  o << "ply\nformat binary_little_endian 1.0\ncomment leapcast Marching Cubes, world mm\n"
    << "element vertex " << m.vertices.size() << "\nproperty float x\nproperty float y\n"
    << "property float z\nelement face " << m.triangles.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string s = o.str();
  s.reserve(s.size() + m.vertices.size() * 12 + m.triangles.size() * 13);
  for (const glm::vec3& v : m.vertices) {
    const float xyz[3] = {v.x, v.y, v.z};
    char b[12];
    std::memcpy(b, xyz, sizeof b);
    s.append(b, sizeof b);
  }
  for (const glm::uvec3& t : m.triangles) {
    const int32_t idx[3] = {int32_t(t.x), int32_t(t.y), int32_t(t.z)};
    char b[12];
    std::memcpy(b, idx, sizeof b);
    s.push_back(char(3));
    s.append(b, sizeof b);
  }
  return s;
}

}  // namespace leapcast::app
