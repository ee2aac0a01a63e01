// The teem-backed NRRD loading that both the volume reader and the distance-field reader use.
#pragma once

#include <teem/nrrd.h>

#include <memory>
#include <string>

#include "orientation.hpp"
#include "voxel_convert.hpp"

namespace leapcast::io::detail {

struct NrrdDeleter {
  void operator()(Nrrd* n) const;
};
using NrrdPtr = std::unique_ptr<Nrrd, NrrdDeleter>;

// Loads a 3-D scalar NRRD (data in native byte order) or throws InputError naming path.
NrrdPtr load_nrrd(const std::string& path);

struct NrrdGeometry {
  Scalar type = Scalar::i16;
  FileGrid grid;  // in LPS
};
NrrdGeometry nrrd_geometry(const Nrrd* nrrd, const std::string& path);

// The value of a "key:=value" line, or "" when there is none.
std::string key_value(const Nrrd* nrrd, const char* key);

}  // namespace leapcast::io::detail
