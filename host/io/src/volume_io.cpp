// Choosing a reader or writer from the path.
#include "leapcast/io/volume_io.hpp"

#include <filesystem>
#include <string>

#include "io_util.hpp"

namespace leapcast::io {

using detail::ends_with_ci;
using detail::fail;

Volume read_volume(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail(path, "no such file or folder");
  if (std::filesystem::is_directory(status)) return read_dicom_series(path);
  if (ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz")) return read_nifti(path);
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) return read_nrrd(path);
  if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd")) return read_metaimage(path);
  fail(path,
       "unknown volume format (expected a DICOM folder, .nii, .nii.gz, .nrrd, .nhdr, .mha or "
       ".mhd)");
}

void write_volume(const Volume& volume, const std::string& path, Compression compression) {
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) {
    write_nrrd(volume, path, compression);
  } else if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd")) {
    write_metaimage(volume, path, compression);
  } else if (ends_with_ci(path, ".nii.gz") || ends_with_ci(path, ".nii")) {
    // NIfTI says compression with the name (.nii.gz), not with an option.
    write_nifti(volume, path);
  } else {
    fail(path, "unknown volume format for writing (use .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz)");
  }
}

void write_volume(const Volume& volume, const std::string& path) {
  write_volume(volume, path, Compression::none);
}

}  // namespace leapcast::io
