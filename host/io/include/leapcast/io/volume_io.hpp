// Reading and writing volumes and fields. Every reader either returns a correct volume or throws
// InputError with a one-line message naming the file and the problem; writers never leave a
// half-written file behind (they write to a temporary name and rename).
//
// World coordinates are patient LPS in mm (x to the patient's left, y posterior, z superior);
// readers convert RAS files and re-index axis-aligned files (reversed, permuted, coronal...) so
// that the Volume's index axes are the world axes, and refuse oblique ones. Stored values become
// HU by the file's rescale (DICOM, NIfTI), rounded and clamped to int16; NRRD and MetaImage have
// no rescale and are kept as stored. See host/io/README.md.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::io {

// How writers that offer a choice store the voxel data. gzip (zlib level 1, fast) is worth it for
// big phantoms and masks; NIfTI chooses by name instead (.nii.gz).
enum class Compression { none, gzip };

// HU = slope * stored + intercept: given by the user (--rescale, a scene's volume.rescale) for a
// file stored in raw scanner units. It replaces the file's own rescale (DICOM
// RescaleSlope/Intercept, NIfTI scl_slope/scl_inter) and applies before the int16 clamp.
struct ValueRescale {
  double slope = 1.0;
  double intercept = 0.0;
};

struct ReadOptions {
  std::optional<ValueRescale> rescale;
};

// Picks the reader from the path: a folder is a DICOM series; .nii / .nii.gz NIfTI-1;
// .nrrd / .nhdr NRRD; .mha / .mhd MetaImage.
Volume read_volume(const std::string& path);
Volume read_volume(const std::string& path, const ReadOptions& options);

Volume read_dicom_series(const std::string& folder, const ReadOptions& options = {});
Volume read_nifti(const std::string& path, const ReadOptions& options = {});
Volume read_nrrd(const std::string& path, const ReadOptions& options = {});
Volume read_metaimage(const std::string& path, const ReadOptions& options = {});

// "SLOPE,INTERCEPT" as given to --rescale; InputError naming `what` unless both are finite
// numbers and the slope is not 0.
ValueRescale parse_rescale(const std::string& text, const std::string& what);

// Writes a volume as int16 HU; the format follows the extension (.nrrd, .nhdr+raw, .nii, .nii.gz,
// .mha, .mhd+raw).
void write_volume(const Volume& volume, const std::string& path);
void write_nrrd(const Volume& volume, const std::string& path);

// The writers above store raw data; these take a Compression (ignored for NIfTI, whose name
// decides). A .nhdr gets its data beside it as <stem>.raw or <stem>.raw.gz.
void write_volume(const Volume& volume, const std::string& path, Compression compression);
// The writer write_volume would use for `path`, chosen now: InputError for an extension no writer
// takes, so a caller can refuse before it reads anything.
using VolumeWriter = std::function<void(const Volume&, Compression)>;
VolumeWriter volume_writer(const std::string& path);
void write_nrrd(const Volume& volume, const std::string& path, Compression compression);
// .nii, or .nii.gz (gzip); int16 with a qform and sform that carry spacing and origin.
void write_nifti(const Volume& volume, const std::string& path);
// .mha (one file) or .mhd plus <stem>.raw (or <stem>.zraw when compressed).
void write_metaimage(const Volume& volume, const std::string& path);
void write_metaimage(const Volume& volume, const std::string& path, Compression compression);

// Ds as a float NRRD with spacing, plus key/value lines that keep lumen_max_hu,
// lumen_threshold_hu and kind, so a field written by prep reads back identical.
void write_distance_field(const DistanceField& field, const std::string& path);
void write_distance_field(const DistanceField& field, const std::string& path,
                          Compression compression);
DistanceField read_distance_field(const std::string& path);

// A uint8 mask (for the lumen) as NRRD, gzip-compressed (masks shrink a hundredfold).
void write_mask_nrrd(const std::vector<uint8_t>& mask, glm::ivec3 dims, glm::dvec3 spacing_mm,
                     glm::dvec3 origin_mm, const std::string& path);
void write_mask_nrrd(const std::vector<uint8_t>& mask, glm::ivec3 dims, glm::dvec3 spacing_mm,
                     glm::dvec3 origin_mm, const std::string& path, Compression compression);

}  // namespace leapcast::io
