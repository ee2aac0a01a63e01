// Turning a scene into a ready Renderer: load or generate the volume, find or build its fields,
// and hand everything to the backend. Shared by every subcommand that renders.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "leapcast/prep/cleanse.hpp"
#include "leapcast/prep/prep.hpp"
#include "leapcast/renderer.hpp"
#include "leapcast/scene/scene.hpp"
#include "progress.hpp"

namespace leapcast::app {

struct LoadedScene {
  scene::Scene scene;
  std::shared_ptr<const Volume> volume;
  std::shared_ptr<const DistanceField> field;
  std::string field_source;     // "file", "cache", "computed" or "none"
  prep::CleanseStats cleansed;  // what cleansing changed, when the scene asks for it
  // The prep cache's path stem (<dir>/<name>) where the renderer may keep its grids as mapped
  // files (Renderer::set_grid_cache); empty for phantoms, filtered volumes and small volumes.
  std::string grid_cache;
  // volume_content_key(*volume) when loading computed it (to find the prep cache), else 0: the
  // renderer then hashes the volume itself for its grid cache.
  uint64_t volume_key = 0;
};

// Volumes with fewer voxels than this build their grids in a few milliseconds and do not get a
// grid cache, unless LEAPCAST_GRID_CACHE=on (off: never).
inline constexpr size_t kGridCacheMinVoxels = size_t(1) << 24;

// The prep-cache stem under which a volume file of `voxels` voxels keeps its grid cache (the
// cleansed volume's under its own), or "" when it gets none: fewer than kGridCacheMinVoxels, or
// LEAPCAST_GRID_CACHE (auto, on or off; anything else is an InputError) says so. The renderer
// maps and `leapcast prep` writes the files under it. When the scene's `distance_field` is a
// prep cache (<stem>.ds.nrrd with its <stem>.prep.json), that stem, wherever `prep --out` put
// it; otherwise the stem of the prep cache beside the volume.
std::string grid_cache_stem(const std::string& volume_path, bool cleansed, size_t voxels,
                            const std::string& distance_field = std::string());

// After prep: writes the grid cache under `stem` for a render of `scene` (its TF and step), from
// the prep result, whose mask and field it releases (write_grid_cache, leapcast/grid_cache.hpp).
// Returns the line to print ("grid cache: 5 files, ..."), or "" after a one-line note on stderr
// when a file could not be written (the first render then builds the grids).
std::string write_prep_grid_cache(const std::string& stem, const Volume& volume,
                                  prep::PrepResult& prepared, const scene::Scene& scene,
                                  Progress& progress);

// Loads the scene's volume (reading the file or generating the phantom) and its Ds: the scene's
// explicit field, else the prep cache beside the volume, else computed now (and cached when the
// volume is a file). Phantoms are cached too, in `cache_dir` when it is given. need_field false:
// the caller only renders, so a scene that does not leap gets no field (field_source "none").
LoadedScene load_scene_data(const scene::Scene& scene, Progress& progress, int threads,
                            bool need_field = true);

// Sends volume, field, TF, lighting and effects to a renderer, after checking that the grids it
// will build fit in memory; `params` are the backend parameters it was made with, which decide
// some of those grids.
void configure_renderer(Renderer& r, const LoadedScene& s,
                        const std::map<std::string, std::string>& params = {});

}  // namespace leapcast::app
