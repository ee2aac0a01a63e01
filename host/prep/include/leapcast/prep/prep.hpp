// The preprocessing pipeline: volume -> lumen mask -> Ds -> a camera to start from, with the
// results cached beside the volume.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/camera.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/prep/segment.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::prep {

// Progress of a named stage ("segment", "distance", "camera", "cache"), fraction in [0, 1].
// Called from the calling thread only. May be empty.
using StageProgressFn = std::function<void(const std::string& stage, double fraction)>;

struct PrepOptions {
  LumenOptions lumen;
};

struct PrepResult {
  LumenStats lumen;
  std::vector<uint8_t> mask;  // 1 = lumen
  DistanceField field;        // kind "lumen", lumen_max_hu = lumen.max_hu
  Camera camera;              // suggest_camera(field, volume origin)
  bool from_cache = false;
  // Why prepare_cached() did not reuse a cache it found (empty when it did, or found none).
  std::string cache_note;
};

// What prep allocates per voxel besides the volume, for the memory check before it starts: the
// lumen mask (1), Ds as float (4), the EDT's inside grid (1) and the run-length segmentation (up
// to about 2 on noisy scans).
inline constexpr double kPrepBytesPerVoxel = 8.0;

// Refused with InputError before allocating when kPrepBytesPerVoxel does not fit
// (leapcast/io/memory_budget.hpp).
PrepResult prepare(const Volume& volume, const PrepOptions& options = {},
                   const StageProgressFn& progress = {});

// A camera inside the lumen, away from the wall, looking along it. It starts from the voxel with
// the largest Ds (the first in memory order on ties), takes the lumen's local axis as the
// principal axis of the surrounding core (lumen voxels connected to it with at least half its Ds,
// within three times its Ds), walks along that axis both ways while Ds stays at least half the
// maximum, and puts the camera at the end of the longer walk (or of the walk that left the grid,
// where a lumen is open at the edge of the scan), looking back along the axis. So it sees the
// longest straight stretch of open lumen: down the pipe, down a colon segment, down the trachea
// from its open top. Throws InputError if the field has no lumen voxel.
Camera suggest_camera(const DistanceField& field, glm::dvec3 origin_mm);

// Where the prep results of a volume live. For a file <dir>/<stem>.<ext> (ext: .nii.gz, .nii,
// .nrrd, .nhdr, .mha, .mhd, or any other single extension) they are <dir>/<stem>.ds.nrrd,
// <dir>/<stem>.lumen.nrrd and <dir>/<stem>.prep.json; for a DICOM folder <parent>/<name>/ they go
// in the parent as <name>.ds.nrrd and so on. A non-empty cache_dir replaces the directory.
struct CachePaths {
  std::string distance_field;
  std::string lumen_mask;
  std::string manifest;  // JSON: volume hash, options, lumen stats, camera
};
CachePaths cache_paths(const std::string& volume_path, const std::string& cache_dir = "");

// A 64-bit hash of the voxel values, dims, spacing and origin; the same for any thread count.
uint64_t volume_hash(const Volume& volume);

// prepare() with a cache: reuses the files at cache_paths(volume_path, cache_dir) when the
// manifest's volume hash, dims, spacing and lumen options match, the distance field reads back
// with the same dims, spacing and threshold, and the XXH3-64 checksums of Ds and of Ds > 0 equal
// those the manifest recorded; otherwise computes and writes them (through leapcast::io; the
// manifest last, so a half-written cache is never reused), and says in cache_note why a cache it
// found was rejected. A reused result has from_cache = true and its mask rebuilt as Ds > 0.
PrepResult prepare_cached(const std::string& volume_path, const Volume& volume,
                          const PrepOptions& options = {}, const std::string& cache_dir = "",
                          const StageProgressFn& progress = {});

// For a field read from a prep cache's <stem>.ds.nrrd (a scene names it directly): what is wrong
// if the manifest beside it, <stem>.prep.json, records another content checksum for it or cannot
// be read; empty if the checksum matches, or if there is no manifest to compare with.
std::string check_cached_field(const std::string& ds_path, const DistanceField& field);
// The field at a prep cache's <stem>.ds.nrrd as a deferred DistanceField (its header and
// content_key from the manifest, load() reading and verifying the file), or nullopt when there is
// no readable manifest of this version. load() throws InputError if the file no longer matches.
std::optional<DistanceField> deferred_cached_field(const std::string& ds_path);
// prepare_cached()'s field as deferred_cached_field() gives it, when the cache's manifest matches
// this volume (its hash, dims, spacing) and these options; nullopt otherwise (then call
// prepare_cached(), which says why it rebuilds). `volume_key` is volume_content_key(volume)
// (leapcast/content_hash.hpp), which a manifest records as "volume_xxh3" so that a caller that
// hashed the volume for the renderer's grid cache does not hash it a second way; a manifest
// without it is checked by volume_hash().
std::optional<DistanceField> deferred_prepared_field(const std::string& volume_path,
                                                     const Volume& volume, uint64_t volume_key,
                                                     const PrepOptions& options = {},
                                                     const std::string& cache_dir = "");

}  // namespace leapcast::prep
