// Reading and writing volumes and fields. Every reader either returns a correct volume or throws
// InputError with a one-line message naming the file and the problem; writers never leave a
// half-written file behind (they write to a temporary name and rename).
#pragma once

#include <string>

#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::io {

// Picks the reader from the path: a folder is a DICOM series; .nii / .nii.gz NIfTI-1;
// .nrrd / .nhdr NRRD; .mha / .mhd MetaImage.
Volume read_volume(const std::string& path);

Volume read_dicom_series(const std::string& folder);
Volume read_nifti(const std::string& path);
Volume read_nrrd(const std::string& path);
Volume read_metaimage(const std::string& path);

// Writes a volume as int16 HU; the format follows the extension (.nrrd, .nhdr+raw, .nii, .nii.gz, .mha).
void write_volume(const Volume& volume, const std::string& path);
void write_nrrd(const Volume& volume, const std::string& path);

// Ds as a float NRRD with spacing, plus key/value lines that keep lumen_max_hu,
// lumen_threshold_hu and kind, so a field written by prep reads back identical.
void write_distance_field(const DistanceField& field, const std::string& path);
DistanceField read_distance_field(const std::string& path);

// A uint8 mask (for the lumen) as NRRD.
void write_mask_nrrd(const std::vector<uint8_t>& mask, glm::ivec3 dims, glm::dvec3 spacing_mm,
                     glm::dvec3 origin_mm, const std::string& path);

}  // namespace leapcast::io
