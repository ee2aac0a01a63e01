// NRRD writers, plus the distance-field reader that needs the leapcast key/value lines.
//
// The header is written by hand rather than through teem: teem names the detached data file
// after the header file it is given, so it cannot write through a temporary name and rename, and
// a NRRD header is a few plain lines. The readers (teem) check every file these writers produce.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "atomic_file.hpp"
#include "io_util.hpp"
#include "leapcast/huge_pages.hpp"
#include "leapcast/io/volume_io.hpp"
#include "nrrd_reader.hpp"

namespace leapcast::io {

namespace {

using detail::fail;
using detail::format_double;

constexpr const char* kKeyLumenMaxHu = "leapcast_lumen_max_hu";
constexpr const char* kKeyLumenThresholdHu = "leapcast_lumen_threshold_hu";
constexpr const char* kKeyKind = "leapcast_kind";

struct NrrdPayload {
  const char* type = "short";
  size_t element_size = 2;
  const void* data = nullptr;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};
  bool has_origin = true;  // false: plain "spacings", no space (Ds has no origin)
  glm::dvec3 origin{0.0};
  std::vector<std::pair<std::string, std::string>> key_values;
};

std::string vec_text(double x, double y, double z) {
  std::string text = "(";
  text += format_double(x);
  text += ',';
  text += format_double(y);
  text += ',';
  text += format_double(z);
  text += ')';
  return text;
}

std::string header_text(const NrrdPayload& p, Compression compression,
                        const std::string& data_file) {
  std::string h = "NRRD0004\n";
  h += "# Complete NRRD file format specification at:\n";
  h += "# http://teem.sourceforge.net/nrrd/format.html\n";
  h += std::string("type: ") + p.type + "\n";
  h += "dimension: 3\n";
  if (p.has_origin) h += "space: left-posterior-superior\n";
  h += "sizes: " + std::to_string(p.dims.x) + " " + std::to_string(p.dims.y) + " " +
       std::to_string(p.dims.z) + "\n";
  if (p.has_origin) {
    h += "space directions: " + vec_text(p.spacing.x, 0, 0) + " " + vec_text(0, p.spacing.y, 0) +
         " " + vec_text(0, 0, p.spacing.z) + "\n";
    h += "kinds: domain domain domain\n";
    h += "space units: \"mm\" \"mm\" \"mm\"\n";
    h += "space origin: " + vec_text(p.origin.x, p.origin.y, p.origin.z) + "\n";
  } else {
    h += "spacings: " + format_double(p.spacing.x) + " " + format_double(p.spacing.y) + " " +
         format_double(p.spacing.z) + "\n";
    h += "kinds: domain domain domain\n";
  }
  if (p.element_size > 1) {
    h += std::string("endian: ") + (std::endian::native == std::endian::little ? "little" : "big") +
         "\n";
  }
  h += std::string("encoding: ") + (compression == Compression::gzip ? "gzip" : "raw") + "\n";
  for (const auto& [key, value] : p.key_values) h += key + ":=" + value + "\n";
  if (!data_file.empty()) h += "data file: " + data_file + "\n";
  return h;
}

void write_payload(detail::AtomicFile& file, const NrrdPayload& p, Compression compression) {
  detail::OutputStream out(
      file, compression == Compression::gzip ? detail::Deflate::gzip : detail::Deflate::none,
      detail::kDeflateLevel);
  const size_t count =
      static_cast<size_t>(p.dims.x) * static_cast<size_t>(p.dims.y) * static_cast<size_t>(p.dims.z);
  out.write(p.data, count * p.element_size);
  out.finish();
}

void write_nrrd_file(const NrrdPayload& p, const std::string& path, Compression compression) {
  for (const auto& [key, value] : p.key_values) {
    if (value.find_first_of("\n\r\\") != std::string::npos) {
      fail(path, "the value of '" + key + "' contains a newline or backslash");
    }
  }
  if (detail::ends_with_ci(path, ".nhdr")) {
    const std::string stem = path.substr(0, path.size() - 5);
    const std::string data_path = stem + (compression == Compression::gzip ? ".raw.gz" : ".raw");
    detail::AtomicFile data(data_path);
    write_payload(data, p, compression);
    detail::AtomicFile header(path);
    header.write(header_text(p, compression, detail::base_name(data_path)));
    data.commit();
    try {
      header.commit();
    } catch (...) {
      std::remove(data_path.c_str());
      throw;
    }
    return;
  }
  if (!detail::ends_with_ci(path, ".nrrd")) fail(path, "a NRRD file must end in .nrrd or .nhdr");
  detail::AtomicFile file(path);
  file.write(header_text(p, compression, "") + "\n");
  write_payload(file, p, compression);
  file.commit();
}

int parse_hu_key(const Nrrd* nrrd, const char* key, const std::string& path) {
  const std::string text = detail::key_value(nrrd, key);
  if (text.empty())
    fail(path, std::string("has no '") + key + "' line; not a leapcast distance field");
  const auto v = detail::parse_int(text);
  if (!v || *v < -32768 || *v > 32767) {
    fail(path, std::string("'") + key + "' is not an int16 HU value: '" + text + "'");
  }
  return static_cast<int>(*v);
}

}  // namespace

void write_nrrd(const Volume& volume, const std::string& path, Compression compression) {
  detail::check_writable(volume, path);
  NrrdPayload p;
  p.type = "short";
  p.element_size = sizeof(int16_t);
  p.data = volume.hu.data();
  p.dims = volume.dims;
  p.spacing = volume.spacing_mm;
  p.origin = volume.origin_mm;
  write_nrrd_file(p, path, compression);
}

void write_nrrd(const Volume& volume, const std::string& path) {
  write_nrrd(volume, path, Compression::none);
}

void write_distance_field(const DistanceField& field, const std::string& path,
                          Compression compression) {
  detail::check_grid(field.dims, field.spacing_mm, glm::dvec3(0.0), field.ds_mm.size(), path);
  if (field.kind.empty()) fail(path, "the distance field kind is empty");
  NrrdPayload p;
  p.type = "float";
  p.element_size = sizeof(float);
  p.data = field.ds_mm.data();
  p.dims = field.dims;
  p.spacing = field.spacing_mm;
  p.has_origin = false;
  p.key_values = {{kKeyLumenMaxHu, std::to_string(field.lumen_max_hu)},
                  {kKeyLumenThresholdHu, std::to_string(field.lumen_threshold_hu)},
                  {kKeyKind, field.kind}};
  write_nrrd_file(p, path, compression);
}

void write_distance_field(const DistanceField& field, const std::string& path) {
  write_distance_field(field, path, Compression::none);
}

DistanceField read_distance_field(const std::string& path) {
  // Float samples are Ds's own values: teem reads them straight into the field.
  std::vector<float> direct;
  auto nrrd = detail::load_nrrd(path, [&](const Nrrd& header, size_t bytes) -> void* {
    if (header.type != nrrdTypeFloat || bytes % sizeof(float) != 0) return nullptr;
    direct = zeroed<float>(bytes / sizeof(float));
    return direct.data();
  });
  const detail::NrrdGeometry g = detail::nrrd_geometry(nrrd.get(), path);
  if (g.type != detail::Scalar::f32) fail(path, "a distance field must hold float samples");
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 unit(0.0);
    unit[a] = 1.0;
    if (g.grid.axis_dir[a] / std::sqrt(glm::dot(g.grid.axis_dir[a], g.grid.axis_dir[a])) != unit) {
      fail(path, "a distance field's axes must run along +x, +y, +z");
    }
  }
  DistanceField field;
  field.dims = g.grid.dims;
  field.spacing_mm = g.grid.spacing;
  field.lumen_max_hu = parse_hu_key(nrrd.get(), kKeyLumenMaxHu, path);
  field.lumen_threshold_hu = parse_hu_key(nrrd.get(), kKeyLumenThresholdHu, path);
  field.kind = detail::key_value(nrrd.get(), kKeyKind);
  if (field.kind.empty()) fail(path, "has no 'leapcast_kind' line; not a leapcast distance field");
  const size_t count = static_cast<size_t>(field.dims.x) * static_cast<size_t>(field.dims.y) *
                       static_cast<size_t>(field.dims.z);
  if (nrrd.get_deleter().borrowed && direct.size() == count) {
    field.ds_mm = std::move(direct);
  } else {
    const auto* data = static_cast<const float*>(nrrd->data);
    field.ds_mm.assign(data, data + count);
  }
  for (size_t i = 0; i < count; ++i) {
    if (!(field.ds_mm[i] >= 0.0f) || !std::isfinite(field.ds_mm[i])) {
      fail(path, "distance " + std::to_string(i) + " is negative or not finite");
    }
  }
  return field;
}

void write_mask_nrrd(const std::vector<uint8_t>& mask, glm::ivec3 dims, glm::dvec3 spacing_mm,
                     glm::dvec3 origin_mm, const std::string& path) {
  write_mask_nrrd(mask, dims, spacing_mm, origin_mm, path, Compression::gzip);
}

void write_mask_nrrd(const std::vector<uint8_t>& mask, glm::ivec3 dims, glm::dvec3 spacing_mm,
                     glm::dvec3 origin_mm, const std::string& path, Compression compression) {
  detail::check_grid(dims, spacing_mm, origin_mm, mask.size(), path);
  NrrdPayload p;
  p.type = "uchar";
  p.element_size = 1;
  p.data = mask.data();
  p.dims = dims;
  p.spacing = spacing_mm;
  p.origin = origin_mm;
  write_nrrd_file(p, path, compression);
}

}  // namespace leapcast::io
