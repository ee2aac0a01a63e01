// The prep cache: Ds and the lumen mask as NRRD beside the volume, plus a JSON manifest that
// records what they were computed from. The io layer's distance-field header has no room for
// arbitrary keys, so the volume hash, the lumen options and the checksums of the cached arrays
// contents live in the manifest.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xxhash.h>
#include <nlohmann/json.hpp>

#include "leapcast/content_hash.hpp"
#include "leapcast/io/output_file.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/prep.hpp"

#include "leapcast/huge_pages.hpp"

namespace leapcast::prep {

namespace {

namespace fs = std::filesystem;

// 2: the manifest records XXH3-64 checksums of Ds and the mask.
constexpr int kManifestVersion = 2;

uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t bits(double v) {
  uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string target_name(LumenTarget t) {
  return t == LumenTarget::kAirway ? "airway" : "largest-enclosed";
}

nlohmann::json options_json(const LumenOptions& o) {
  nlohmann::json seed = nullptr;
  if (o.seed) seed = {o.seed->x, o.seed->y, o.seed->z};
  return {{"threshold_hu", o.threshold_hu}, {"target", target_name(o.target)}, {"seed", seed}};
}

nlohmann::json vec(glm::dvec3 v) {
  return {v.x, v.y, v.z};
}
nlohmann::json vec(glm::ivec3 v) {
  return {v.x, v.y, v.z};
}
glm::dvec3 dvec(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
glm::ivec3 ivec(const nlohmann::json& j) {
  return {j.at(0).get<int>(), j.at(1).get<int>(), j.at(2).get<int>()};
}

// The arrays as they are in memory, so the checksum does not depend on the file's encoding.
template <typename T>
std::string checksum(const std::vector<T>& v) {
  return hex(XXH3_64bits(v.data(), v.size() * sizeof(T)));
}

bool same_spacing(glm::dvec3 a, glm::dvec3 b) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(a[i] - b[i]) > 1e-6 * std::max(1.0, std::abs(a[i]))) return false;
  }
  return true;
}

nlohmann::json manifest_of(const Volume& v, uint64_t hash, const LumenOptions& o,
                           const PrepResult& r, const CachePaths& paths) {
  const LumenStats& s = r.lumen;
  return {{"leapcast_prep_manifest", kManifestVersion},
          {"volume_hash", hex(hash)},
          {"volume_xxh3", hex(volume_content_key(v))},
          {"dims", vec(v.dims)},
          {"spacing_mm", vec(v.spacing_mm)},
          {"origin_mm", vec(v.origin_mm)},
          {"lumen_options", options_json(o)},
          {"lumen",
           {{"voxels", s.voxels},
            {"bbox_min", vec(s.bbox_min)},
            {"bbox_max", vec(s.bbox_max)},
            {"seed", vec(s.seed)},
            {"max_hu", s.max_hu},
            {"threshold_hu", s.threshold_hu},
            {"components", s.components},
            {"enclosed_components", s.enclosed_components}}},
          {"camera",
           {{"position_mm", vec(r.camera.position)},
            {"look_at_mm", vec(r.camera.look_at)},
            {"up", vec(r.camera.up)},
            {"fov_y_deg", r.camera.fov_y_deg}}},
          {"distance_field", fs::path(paths.distance_field).filename().string()},
          {"lumen_mask", fs::path(paths.lumen_mask).filename().string()},
          {"content_xxh3",
           {{"distance_field", checksum(r.field.ds_mm)}, {"lumen_mask", checksum(r.mask)}}}};
}

// The cached result if the manifest and the field match this volume and these options. Otherwise
// false, with `why` saying what did not match (empty when there was no cache to reject).
bool try_load(const Volume& v, uint64_t hash, const LumenOptions& o, const CachePaths& paths,
              PrepResult& out, std::string& why) {
  std::error_code ec;
  if (!fs::is_regular_file(paths.manifest, ec)) return false;
  if (!fs::is_regular_file(paths.distance_field, ec)) {
    why = paths.distance_field + " is missing";
    return false;
  }
  nlohmann::json m;
  std::string ds_sum, mask_sum;
  try {
    std::ifstream in(paths.manifest);
    m = nlohmann::json::parse(in);
    const int version = m.at("leapcast_prep_manifest").get<int>();
    if (version != kManifestVersion) {
      why = "manifest version " + std::to_string(version) + ", not " +
            std::to_string(kManifestVersion);
      return false;
    }
    if (m.at("volume_hash").get<std::string>() != hex(hash)) {
      why = "made from another volume (its hash differs)";
      return false;
    }
    if (ivec(m.at("dims")) != v.dims || !same_spacing(dvec(m.at("spacing_mm")), v.spacing_mm)) {
      why = "made for other dims or spacing";
      return false;
    }
    if (m.at("lumen_options") != options_json(o)) {
      why = "made with other lumen options";
      return false;
    }
    ds_sum = m.at("content_xxh3").at("distance_field").get<std::string>();
    mask_sum = m.at("content_xxh3").at("lumen_mask").get<std::string>();
    const nlohmann::json& s = m.at("lumen");
    out.lumen.voxels = s.at("voxels").get<size_t>();
    out.lumen.bbox_min = ivec(s.at("bbox_min"));
    out.lumen.bbox_max = ivec(s.at("bbox_max"));
    out.lumen.seed = ivec(s.at("seed"));
    out.lumen.max_hu = s.at("max_hu").get<int>();
    out.lumen.threshold_hu = s.at("threshold_hu").get<int>();
    out.lumen.components = s.at("components").get<size_t>();
    out.lumen.enclosed_components = s.at("enclosed_components").get<size_t>();
    const nlohmann::json& c = m.at("camera");
    out.camera.position = dvec(c.at("position_mm"));
    out.camera.look_at = dvec(c.at("look_at_mm"));
    out.camera.up = dvec(c.at("up"));
    out.camera.fov_y_deg = c.at("fov_y_deg").get<double>();
  } catch (const nlohmann::json::exception& e) {
    why = std::string("unreadable manifest (") + e.what() + ")";
    return false;  // an unreadable manifest is a stale cache, not an error
  }
  try {
    out.field = io::read_distance_field(paths.distance_field);
  } catch (const InputError& e) {
    why = e.what();
    return false;
  }
  if (out.field.dims != v.dims || !same_spacing(out.field.spacing_mm, v.spacing_mm) ||
      out.field.kind != "lumen" || out.field.lumen_threshold_hu != o.threshold_hu ||
      out.field.lumen_max_hu != out.lumen.max_hu) {
    why = paths.distance_field + ": its header does not match the manifest";
    return false;
  }
  if (checksum(out.field.ds_mm) != ds_sum) {
    why = paths.distance_field + ": its content checksum differs from the manifest's";
    return false;
  }
  out.mask = zeroed<uint8_t>(out.field.ds_mm.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, out.mask.size(), 1 << 16),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i)
                        out.mask[i] = out.field.ds_mm[i] > 0.0f ? 1 : 0;
                    });
  // The mask file is not read: prep's mask is exactly Ds > 0, which its checksum confirms.
  if (checksum(out.mask) != mask_sum) {
    why = paths.distance_field + ": Ds > 0 is not the lumen mask the manifest recorded";
    return false;
  }
  out.from_cache = true;
  return true;
}

}  // namespace

CachePaths cache_paths(const std::string& volume_path, const std::string& cache_dir) {
  if (volume_path.empty()) throw InputError("prep cache: empty volume path");
  fs::path p = fs::path(volume_path).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "folder/" names the folder
  std::string name = p.filename().string();
  std::error_code ec;
  if (!fs::is_directory(p, ec)) {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    bool stripped = false;
    for (const char* ext : {".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd"}) {
      const std::string e = ext;
      if (lower.size() > e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0) {
        name.resize(name.size() - e.size());
        stripped = true;
        break;
      }
    }
    if (!stripped && p.has_extension()) name = p.stem().string();
  }
  if (name.empty() || name == "." || name == "..") {
    throw InputError("prep cache: cannot name cache files for '" + volume_path + "'");
  }
  const fs::path dir = cache_dir.empty() ? p.parent_path() : fs::path(cache_dir);
  return {(dir / (name + ".ds.nrrd")).string(), (dir / (name + ".lumen.nrrd")).string(),
          (dir / (name + ".prep.json")).string()};
}

uint64_t volume_hash(const Volume& volume) {
  volume.validate("volume hash");
  constexpr size_t kChunk = 1 << 20;
  const size_t n = volume.hu.size();
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<uint64_t> part(chunks);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t c = r.begin(); c != r.end(); ++c) {
                        const size_t b = c * kChunk, e = std::min(n, b + kChunk);
                        uint64_t h = mix(c);
                        size_t i = b;
                        for (; i + 4 <= e; i += 4) {
                          uint64_t w = 0;
                          std::memcpy(&w, volume.hu.data() + i, sizeof w);
                          h = (h ^ w) * 0x100000001B3ull;
                          h ^= h >> 29;
                        }
                        for (; i < e; ++i)
                          h = (h ^ static_cast<uint16_t>(volume.hu[i])) * 0x100000001B3ull;
                        part[c] = mix(h);
                      }
                    });
  uint64_t h =
      mix(static_cast<uint64_t>(volume.dims.x) | static_cast<uint64_t>(volume.dims.y) << 21 |
          static_cast<uint64_t>(volume.dims.z) << 42);
  for (int a = 0; a < 3; ++a)
    h = mix(h ^ bits(volume.spacing_mm[a])) ^ mix(bits(volume.origin_mm[a]) + a);
  for (uint64_t p : part) h = mix(h ^ p);
  return h;
}

std::string check_cached_field(const std::string& ds_path, const DistanceField& field) {
  const std::string suffix = ".ds.nrrd";
  if (ds_path.size() <= suffix.size() ||
      ds_path.compare(ds_path.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return "";
  }
  const std::string manifest = ds_path.substr(0, ds_path.size() - suffix.size()) + ".prep.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return "";
  try {
    std::ifstream in(manifest);
    const nlohmann::json m = nlohmann::json::parse(in);
    const int version = m.at("leapcast_prep_manifest").get<int>();
    if (version != kManifestVersion) {
      return manifest + ": manifest version " + std::to_string(version) + ", not " +
             std::to_string(kManifestVersion) + ", so " + ds_path + " cannot be verified";
    }
    if (m.at("content_xxh3").at("distance_field").get<std::string>() != checksum(field.ds_mm)) {
      return ds_path + ": its content checksum differs from the one " + manifest + " recorded";
    }
  } catch (const nlohmann::json::exception& e) {
    return manifest + ": unreadable manifest (" + e.what() + ")";
  }
  return "";
}

std::optional<DistanceField> deferred_cached_field(const std::string& ds_path) {
  const std::string suffix = ".ds.nrrd";
  if (ds_path.size() <= suffix.size() ||
      ds_path.compare(ds_path.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return std::nullopt;
  }
  const std::string manifest = ds_path.substr(0, ds_path.size() - suffix.size()) + ".prep.json";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec) || !fs::is_regular_file(ds_path, ec)) return std::nullopt;
  DistanceField f;
  std::string sum;
  try {
    std::ifstream in(manifest);
    const nlohmann::json m = nlohmann::json::parse(in);
    if (m.at("leapcast_prep_manifest").get<int>() != kManifestVersion) return std::nullopt;
    f.dims = ivec(m.at("dims"));
    f.spacing_mm = dvec(m.at("spacing_mm"));
    f.lumen_max_hu = m.at("lumen").at("max_hu").get<int>();
    f.lumen_threshold_hu = m.at("lumen_options").at("threshold_hu").get<int>();
    sum = m.at("content_xxh3").at("distance_field").get<std::string>();
    f.content_key = std::stoull(sum, nullptr, 16);
  } catch (const std::exception&) {
    return std::nullopt;  // the caller reads the file and reports what is wrong with it
  }
  f.kind = "lumen";
  f.load = [ds_path, manifest, sum, header = f] {
    DistanceField full = io::read_distance_field(ds_path);
    if (checksum(full.ds_mm) != sum || full.dims != header.dims ||
        full.lumen_max_hu != header.lumen_max_hu) {
      throw InputError(ds_path + ": it changed since " + manifest +
                       " was written; run leapcast prep again");
    }
    full.content_key = header.content_key;
    return full;
  };
  return f;
}

std::optional<DistanceField> deferred_prepared_field(const std::string& volume_path,
                                                     const Volume& volume, uint64_t volume_key,
                                                     const PrepOptions& options,
                                                     const std::string& cache_dir) {
  const CachePaths paths = cache_paths(volume_path, cache_dir);
  std::error_code ec;
  if (!fs::is_regular_file(paths.manifest, ec)) return std::nullopt;
  try {
    std::ifstream in(paths.manifest);
    const nlohmann::json m = nlohmann::json::parse(in);
    // The manifest's own hash of the volume: the XXH3 key the caller has, or else the older one.
    const bool same_volume =
        m.contains("volume_xxh3")
            ? m.at("volume_xxh3").get<std::string>() == hex(volume_key)
            : m.at("volume_hash").get<std::string>() == hex(volume_hash(volume));
    if (m.at("leapcast_prep_manifest").get<int>() != kManifestVersion || !same_volume ||
        ivec(m.at("dims")) != volume.dims ||
        !same_spacing(dvec(m.at("spacing_mm")), volume.spacing_mm) ||
        m.at("lumen_options") != options_json(options.lumen)) {
      return std::nullopt;
    }
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
  return deferred_cached_field(paths.distance_field);
}

PrepResult prepare_cached(const std::string& volume_path, const Volume& volume,
                          const PrepOptions& options, const std::string& cache_dir,
                          const StageProgressFn& progress) {
  const CachePaths paths = cache_paths(volume_path, cache_dir);
  const auto report = [&](double f) {
    if (progress) progress("cache", f);
  };
  report(0.0);
  const uint64_t hash = volume_hash(volume);
  PrepResult cached;
  std::string why;
  if (try_load(volume, hash, options.lumen, paths, cached, why)) {
    // A manifest from before "volume_xxh3" gets it, so that later renders hash the volume once.
    bool has_key = true;
    try {
      std::ifstream in(paths.manifest);
      has_key = nlohmann::json::parse(in).contains("volume_xxh3");
    } catch (const nlohmann::json::exception&) {
    }
    if (!has_key) {
      io::write_file(paths.manifest,
                     manifest_of(volume, hash, options.lumen, cached, paths).dump(2) + "\n");
    }
    report(1.0);
    return cached;
  }
  PrepResult out = prepare(volume, options, progress);
  if (!why.empty()) out.cache_note = "prep cache " + paths.manifest + " rejected: " + why;
  report(0.5);
  std::error_code ec;
  const fs::path dir = fs::path(paths.manifest).parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  io::write_distance_field(out.field, paths.distance_field);
  io::write_mask_nrrd(out.mask, volume.dims, volume.spacing_mm, volume.origin_mm, paths.lumen_mask);
  io::write_file(paths.manifest,
                 manifest_of(volume, hash, options.lumen, out, paths).dump(2) + "\n");
  report(1.0);
  return out;
}

}  // namespace leapcast::prep
