// Choosing a reader or writer from the path.
#include "leapcast/io/volume_io.hpp"

#include <cmath>
#include <filesystem>
#include <string>

#include "io_util.hpp"

namespace leapcast::io {

using detail::ends_with_ci;
using detail::fail;

Volume read_volume(const std::string& path) {
  return read_volume(path, {});
}

Volume read_volume(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail(path, "no such file or folder");
  if (options.rescale) {
    const ValueRescale& r = *options.rescale;
    if (!std::isfinite(r.slope) || r.slope == 0.0 || !std::isfinite(r.intercept)) {
      fail(path, "the rescale must have a finite, non-zero slope and a finite intercept");
    }
  }
  if (std::filesystem::is_directory(status)) return read_dicom_series(path, options);
  if (ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz")) {
    return read_nifti(path, options);
  }
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) return read_nrrd(path, options);
  if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd")) {
    return read_metaimage(path, options);
  }
  fail(path,
       "unknown volume format (expected a DICOM folder, .nii, .nii.gz, .nrrd, .nhdr, .mha or "
       ".mhd)");
}

ValueRescale parse_rescale(const std::string& text, const std::string& what) {
  const auto comma = text.find(',');
  const auto slope =
      comma == std::string::npos ? std::nullopt : detail::parse_double(text.substr(0, comma));
  const auto intercept =
      comma == std::string::npos ? std::nullopt : detail::parse_double(text.substr(comma + 1));
  if (!slope || !intercept || *slope == 0.0) {
    throw InputError(what + ": '" + text +
                     "' is not SLOPE,INTERCEPT (two finite numbers, the slope not 0; HU = SLOPE "
                     "* stored + INTERCEPT, e.g. 1,-1024)");
  }
  return {*slope, *intercept};
}

VolumeWriter volume_writer(const std::string& path) {
  if (ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr")) {
    return [path](const Volume& v, Compression c) { write_nrrd(v, path, c); };
  }
  if (ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd")) {
    return [path](const Volume& v, Compression c) { write_metaimage(v, path, c); };
  }
  if (ends_with_ci(path, ".nii.gz") || ends_with_ci(path, ".nii")) {
    // NIfTI says compression with the name (.nii.gz), not with an option.
    return [path](const Volume& v, Compression) { write_nifti(v, path); };
  }
  fail(path, "unknown volume format for writing (use .nrrd, .nhdr, .mha, .mhd, .nii or .nii.gz)");
}

void write_volume(const Volume& volume, const std::string& path, Compression compression) {
  volume_writer(path)(volume, compression);
}

void write_volume(const Volume& volume, const std::string& path) {
  write_volume(volume, path, Compression::none);
}

}  // namespace leapcast::io
