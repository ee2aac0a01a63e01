#include "session.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "leapcast/content_hash.hpp"
#include "leapcast/grid_cache.hpp"
#include "leapcast/io/memory_budget.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/cleanse.hpp"
#include "leapcast/prep/phantom.hpp"
#include "leapcast/prep/prefilter.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/prep/resample.hpp"

namespace leapcast::app {

namespace {

// A name for the cleansed volume's prep cache: the file's cache stem with ".cleansed" added, so
// prep::cache_paths puts its files beside the file's own.
std::string cleansed_cache_name(const std::string& volume_path) {
  std::string ds = prep::cache_paths(volume_path).distance_field;
  ds.resize(ds.size() - std::string(".ds.nrrd").size());
  return ds + ".cleansed.nrrd";
}

const char* const kDsSuffix = ".ds.nrrd";

// cache_paths()'s stem: the Ds file's path without its suffix.
std::string stem_of(const std::string& ds) {
  return ds.substr(0, ds.size() - std::string(kDsSuffix).size());
}

}  // namespace

std::string grid_cache_stem(const std::string& volume_path, bool cleansed, size_t voxels,
                            const std::string& distance_field) {
  const char* env = std::getenv("LEAPCAST_GRID_CACHE");
  const std::string mode = env ? env : "auto";
  if (mode != "auto" && mode != "on" && mode != "off") {
    throw InputError("LEAPCAST_GRID_CACHE must be auto, on or off, got '" + mode + "'");
  }
  if (mode == "off" || (mode == "auto" && voxels < kGridCacheMinVoxels)) return "";
  // Beside the prep cache the scene's Ds comes from, which `prep --out` puts in another folder.
  const size_t suffix = std::string(kDsSuffix).size();
  std::error_code ec;
  if (!cleansed && distance_field.size() > suffix &&
      distance_field.compare(distance_field.size() - suffix, suffix, kDsSuffix) == 0 &&
      std::filesystem::is_regular_file(stem_of(distance_field) + ".prep.json", ec)) {
    return stem_of(distance_field);
  }
  return stem_of(
      prep::cache_paths(cleansed ? cleansed_cache_name(volume_path) : volume_path).distance_field);
}

std::string write_prep_grid_cache(const std::string& stem, const Volume& volume,
                                  prep::PrepResult& prepared, const scene::Scene& scene,
                                  Progress& progress) {
  prepared.mask = decltype(prepared.mask)();  // on disk already; the grids need volume and Ds
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const GridCacheWritten w = write_grid_cache(
        stem, volume, std::move(prepared.field), scene.transfer_function, scene.effects.step_mm,
        [&](double f) { progress.update("grid cache", f); });
    progress.finish("grid cache");
    if (!w.note.empty()) std::fprintf(stderr, "leapcast: grid cache: %s\n", w.note.c_str());
    char buf[96];
    std::snprintf(buf, sizeof buf, "grid cache: %zu files, %.2f GB in %.2f s: ", w.files.size(),
                  double(w.bytes) / 1e9,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return buf + stem + ".*.grid\n";
  } catch (const std::runtime_error& e) {
    progress.finish("grid cache");
    std::fprintf(stderr, "leapcast: %s; the first render builds the grids\n", e.what());
    return "";
  }
}

LoadedScene load_scene_data(const scene::Scene& s, Progress& progress, int threads,
                            bool need_field) {
  LoadedScene out;
  out.scene = s;
  auto stage = [&progress](const std::string& name, double f) { progress.update(name, f); };
  if (!s.volume.phantom.empty()) {
    prep::PhantomOptions po;
    po.kind = s.volume.phantom;
    po.seed = s.volume.seed;
    if (s.volume.size) po.dims = *s.volume.size;
    po.threads = threads;
    progress.update("phantom " + po.kind, 0.0);
    auto vol = std::make_shared<Volume>(prep::make_phantom(po).volume);
    progress.finish("phantom " + po.kind);
    out.volume = vol;
  } else {
    progress.update("read volume", 0.0);
    io::ReadOptions read;
    if (s.volume.rescale) read.rescale = io::ValueRescale{s.volume.rescale->x, s.volume.rescale->y};
    out.volume = std::make_shared<Volume>(io::read_volume(s.volume.path, read));
    progress.finish("read volume");
  }
  const bool resampled =
      prep::resampled_dims(*out.volume, s.effects.resample_mm) != out.volume->dims;
  const bool filtered = s.effects.prefilter_mm > 0.0 || resampled;
  if (s.effects.prefilter_mm > 0.0) {
    progress.update("prefilter", 0.0);
    out.volume = std::make_shared<Volume>(
        prep::prefilter_volume(*out.volume, s.effects.prefilter_mm, threads));
    progress.finish("prefilter");
  }
  if (resampled) {
    progress.update("resample", 0.0);
    out.volume = std::make_shared<Volume>(
        prep::resample_volume(*out.volume, s.effects.resample_mm, threads));
    progress.finish("resample");
  }
  if (s.cleanse.on) {
    progress.update("cleanse", 0.0);
    prep::CleanseOptions co;
    co.fluid_hu = s.cleanse.fluid_hu;
    co.tissue_hu = s.cleanse.tissue_hu;
    out.volume = std::make_shared<Volume>(prep::cleanse_volume(*out.volume, co, &out.cleansed));
    progress.finish("cleanse");
  }
  // The name the prep cache of this file (or of its cleansed volume) goes by, worked out once.
  const std::string cache_name =
      s.volume.phantom.empty() ? (s.cleanse.on ? cleansed_cache_name(s.volume.path) : s.volume.path)
                               : std::string();
  if (s.volume.phantom.empty() && !filtered) {
    out.grid_cache =
        grid_cache_stem(s.volume.path, s.cleanse.on, out.volume->hu.size(), s.distance_field);
  }
  const bool leaps = s.effects.leap != LeapMode::kPure && s.effects.leap != LeapMode::kZbuffer;
  // A scene's explicit Ds describes the volume as read, not the cleansed or resampled one. A
  // caller that only renders without leaping does not read it (it is twice the volume's bytes).
  // A one-shot render that keeps its grids leaves a prep-cache Ds unread: the renderer maps the
  // grids built from it (Renderer::set_grid_cache) and loads it only when they are not there.
  if (!s.distance_field.empty() && !s.cleanse.on && !resampled && leaps && !need_field &&
      !out.grid_cache.empty()) {
    std::optional<DistanceField> d = prep::deferred_cached_field(s.distance_field);
    if (d && d->dims == out.volume->dims) {
      out.field = std::make_shared<DistanceField>(std::move(*d));
      out.field_source = "file";
    }
  }
  if (!out.field && !s.distance_field.empty() && !s.cleanse.on && !resampled &&
      (leaps || need_field)) {
    auto f = std::make_shared<DistanceField>(io::read_distance_field(s.distance_field));
    if (f->dims != out.volume->dims) {
      throw InputError(s.distance_field + ": distance field is " + std::to_string(f->dims.x) + "x" +
                       std::to_string(f->dims.y) + "x" + std::to_string(f->dims.z) +
                       " but the volume is " + std::to_string(out.volume->dims.x) + "x" +
                       std::to_string(out.volume->dims.y) + "x" +
                       std::to_string(out.volume->dims.z));
    }
    // A field prep wrote is checked against its manifest; a bad one is rebuilt below.
    const std::string bad = prep::check_cached_field(s.distance_field, *f);
    if (bad.empty()) {
      if (auto header = prep::deferred_cached_field(s.distance_field))
        f->content_key = header->content_key;  // verified just now by check_cached_field
      out.field = f;
      out.field_source = "file";
    } else {
      std::fprintf(stderr, "leapcast: %s; rebuilding the distance field\n", bad.c_str());
    }
  }
  if (!out.field && leaps && !need_field && !out.grid_cache.empty() && s.volume.phantom.empty() &&
      !filtered) {
    // The volume is final here (cleansed, never filtered): its key serves the grid cache too.
    out.volume_key = volume_content_key(*out.volume);
    std::optional<DistanceField> d =
        prep::deferred_prepared_field(cache_name, *out.volume, out.volume_key);
    if (d) {
      out.field = std::make_shared<DistanceField>(std::move(*d));
      out.field_source = "cache";
    }
  }
  if (!out.field && leaps) {
    // The cache is keyed to the file's own voxels: a filtered volume is prepared afresh, and a
    // cleansed one has its own cache beside the file's (<stem>.cleansed.ds.nrrd and so on).
    prep::PrepResult r = s.volume.phantom.empty() && !filtered
                             ? prep::prepare_cached(cache_name, *out.volume, {}, "", stage)
                             : prep::prepare(*out.volume, {}, stage);
    progress.finish("prep");
    if (!r.cache_note.empty())
      std::fprintf(stderr, "leapcast: %s; rebuilt\n", r.cache_note.c_str());
    out.field_source = r.from_cache ? "cache" : "computed";
    out.field = std::make_shared<DistanceField>(std::move(r.field));
  } else if (!out.field) {
    out.field_source = "none";
  }
  return out;
}

namespace {

// Bytes per voxel of the grids a backend builds from the volume and Ds, for the memory check,
// from the backend's parameters (`params` as --param gave them). software
// (driver/software/padded_grid.hpp): VoxelRecord 8 and cell_max 2; leaping adds the Ds units 2
// and the cell distance 1, and cell_distance=exact its two sweep buffers 2. A bricks layout is
// built in row order and reordered, so the records are held twice for a moment (8 more), and
// keeps cell_max in row order too (2), plus the cell distance's row-order copy when leaping (1).
// exact, systemc and rtl: the 12-bit voxel and Ds images 2 + 2, their banked device copies 2 + 2
// and the padded banks 2 + 2.
// Grids the software renderer keeps in the grid cache (`grid_cache`, row order, central
// differences) cost no memory of their own: only the pages a frame touches, which the kernel can
// drop again. That holds whether a file is there and accepted or missing or rejected, since the
// renderer then streams it onto its file and maps that (SoftwareRenderer::volume_grids), as long
// as the cache's folder takes new files; one that does not gets them built in memory, counted
// here when a file is missing (a present one there is trusted: telling whether it will be
// accepted would take its checksum pass). A deferred Ds (`deferred_field`) counts its 4 bytes
// per voxel: it is loaded for a moment when its Ds units or check verdict are missing or
// rejected, which only the checksum pass would tell apart.
double render_bytes_per_voxel(const std::string& backend,
                              const std::map<std::string, std::string>& params, bool leaps,
                              const std::string& grid_cache, bool sobel, bool deferred_field) {
  if (backend != "software") return 12.0;
  const auto param = [&params](const std::string& name) {
    const auto it = params.find(name);
    return it == params.end() ? std::string() : it->second;
  };
  const bool bricks = param("layout").rfind("bricks", 0) == 0;
  const bool cached = !grid_cache.empty() && !bricks;
  const auto present = [&](const char* suffix) {
    std::error_code ec;
    return cached && std::filesystem::is_regular_file(grid_cache + suffix, ec);
  };
  const std::filesystem::path folder = std::filesystem::path(grid_cache).parent_path();
  const bool writable = cached && ::access(folder.empty() ? "." : folder.c_str(), W_OK | X_OK) == 0;
  const auto kept = [&](const char* suffix) { return writable || present(suffix); };
  const bool mapped_volume = !sobel && kept(".records.grid") && kept(".cellmax.grid");
  double b = mapped_volume ? 0.0 : 10.0;
  if (leaps) {
    b +=
        (kept(".dsunits.grid") ? 0.0 : 2.0) + 1.0 + (param("cell_distance") == "exact" ? 2.0 : 0.0);
    if (deferred_field) b += 4.0;
  }
  if (bricks) b += 10.0 + (leaps ? 1.0 : 0.0);
  return b;
}

}  // namespace

void configure_renderer(Renderer& r, const LoadedScene& s,
                        const std::map<std::string, std::string>& params) {
  const glm::ivec3 d = s.volume->dims;
  const LeapMode m = s.scene.effects.leap;
  const bool leaps = m != LeapMode::kPure && m != LeapMode::kZbuffer;
  // The grids are padded by an apron of up to two voxels on each side.
  io::check_memory(
      io::grid_bytes(d + glm::ivec3(4),
                     render_bytes_per_voxel(r.name(), params, leaps, s.grid_cache,
                                            s.scene.effects.gradient == Gradient::kSobel,
                                            s.field && s.field->deferred())),
      "the " + r.name() + " renderer for a " + std::to_string(d.x) + "x" + std::to_string(d.y) +
          "x" + std::to_string(d.z) + " volume");
  r.set_grid_cache(
      s.grid_cache,
      [](const std::string& line) { std::fprintf(stderr, "leapcast: %s\n", line.c_str()); },
      s.volume_key);
  r.set_volume(s.volume);
  std::shared_ptr<const DistanceField> field = s.field;
  // Only the software backend renders a deferred field from its kept grids.
  if (field && field->deferred() && (r.name() != "software" || s.grid_cache.empty())) {
    field = std::make_shared<DistanceField>(field->load());
  }
  r.set_distance_field(field);
  r.set_transfer_function(s.scene.transfer_function);
  r.set_lighting(s.scene.lighting);
  r.set_effects(s.scene.effects);
}

}  // namespace leapcast::app
