// The teem-backed NRRD loading that both the volume reader and the distance-field reader use.
#pragma once

#include <teem/nrrd.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "orientation.hpp"
#include "voxel_convert.hpp"

namespace leapcast::io::detail {

// borrowed: nrrd->data is the caller's buffer (load_nrrd's `into`), which teem must not free.
struct NrrdDeleter {
  bool borrowed = false;
  void operator()(Nrrd* n) const;
};
using NrrdPtr = std::unique_ptr<Nrrd, NrrdDeleter>;

// Where the voxel data goes: given the header (no data yet) and the data's size in bytes, a
// buffer of exactly that many bytes that the caller owns and that teem reads the file into, or
// nullptr for a buffer of load_nrrd's own. A caller whose final buffer holds the file's bytes as
// they are (the usual raw float Ds, int16 CT in Volume order) so saves a copy of the volume.
using NrrdDataTarget = std::function<void*(const Nrrd& header, size_t bytes)>;

// Loads a 3-D scalar NRRD (data in native byte order) or throws InputError naming path. When
// `into` gave a buffer, the returned nrrd->data is it (NrrdDeleter::borrowed).
NrrdPtr load_nrrd(const std::string& path, const NrrdDataTarget& into = {});

struct NrrdGeometry {
  Scalar type = Scalar::i16;
  FileGrid grid;  // in LPS
};
NrrdGeometry nrrd_geometry(const Nrrd* nrrd, const std::string& path);

// The value of a "key:=value" line, or "" when there is none.
std::string key_value(const Nrrd* nrrd, const char* key);

}  // namespace leapcast::io::detail
