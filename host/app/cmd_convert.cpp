#include <cstdio>
#include <string>

#include "commands.hpp"
#include "leapcast/io/volume_io.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::app {

int run_convert(const ConvertArgs& a) {
  io::ReadOptions options;
  if (!a.rescale.empty()) options.rescale = io::parse_rescale(a.rescale, "--rescale");
  io::Compression compression = io::Compression::none;
  if (a.compression == "gzip") {
    compression = io::Compression::gzip;
  } else if (a.compression != "none") {
    throw InputError("--compression: '" + a.compression + "' is not one of none, gzip");
  }
  // The format is checked before the (possibly long) read, and the output is written only after
  // a good read, so a bad input leaves no file behind.
  const io::VolumeWriter write = io::volume_writer(a.out);
  const Volume v = io::read_volume(a.in, options);
  write(v, compression);
  std::printf("%s -> %s: %d x %d x %d voxels, %.4f x %.4f x %.4f mm, int16 HU\n", a.in.c_str(),
              a.out.c_str(), v.dims.x, v.dims.y, v.dims.z, v.spacing_mm.x, v.spacing_mm.y,
              v.spacing_mm.z);
  return 0;
}

}  // namespace leapcast::app
