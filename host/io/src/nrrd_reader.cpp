// NRRD (.nrrd attached, .nhdr detached, including multi-file "data file: name.%d 1 93 1"
// headers), read through teem, which handles every encoding and header variant. Values are kept
// as stored: NRRD has no standard rescale, and some scans (VTK's headsq) are not in HU.
#include "nrrd_reader.hpp"

#include <sys/stat.h>
#include <teem/nrrd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "buffer.hpp"
#include "io_util.hpp"
#include "leapcast/io/volume_io.hpp"
#include "orientation.hpp"
#include "voxel_convert.hpp"

namespace leapcast::io {

namespace detail {

namespace {

// teem's errors are a stack of "[nrrd] function: text" lines, outermost first. The outer ones
// only say "trouble"; the innermost one or two say what was wrong with the file.
std::string teem_error() {
  char* err = biffGetDone(NRRD);
  std::string text = err != nullptr ? err : "";
  std::free(err);
  std::vector<std::string> useful;
  for (auto line : split(text, "\n")) {
    std::string l(trim(line));
    if (const auto colon = l.find(": "); l.rfind("[", 0) == 0 && colon != std::string::npos) {
      l = l.substr(colon + 2);
    }
    if (l.empty() || l == "trouble" || l.rfind("trouble reading", 0) == 0 ||
        l.find("but there were problems") != std::string::npos) {
      continue;
    }
    useful.push_back(l);
  }
  if (useful.empty()) return "cannot read the NRRD (unknown teem error)";
  std::string detail = useful.back();
  if (useful.size() >= 2) detail = useful[useful.size() - 2] + ": " + detail;
  if (detail.find("fread got only") != std::string::npos ||
      detail.find("EOF") != std::string::npos) {
    return "the NRRD voxel data is truncated (" + detail + ")";
  }
  return "cannot read the NRRD: " + detail;
}

Scalar scalar_of(int type, const std::string& path) {
  switch (type) {
    case nrrdTypeChar:
      return Scalar::i8;
    case nrrdTypeUChar:
      return Scalar::u8;
    case nrrdTypeShort:
      return Scalar::i16;
    case nrrdTypeUShort:
      return Scalar::u16;
    case nrrdTypeInt:
      return Scalar::i32;
    case nrrdTypeUInt:
      return Scalar::u32;
    case nrrdTypeLLong:
      return Scalar::i64;
    case nrrdTypeULLong:
      return Scalar::u64;
    case nrrdTypeFloat:
      return Scalar::f32;
    case nrrdTypeDouble:
      return Scalar::f64;
    default:
      break;
  }
  fail(path, "has an unsupported NRRD sample type (block data)");
}

// Converts a vector in the file's space to our LPS world.
glm::dvec3 to_lps(int space, const double* v) {
  switch (space) {
    case nrrdSpaceRightAnteriorSuperior:
      return {-v[0], -v[1], v[2]};
    case nrrdSpaceLeftAnteriorSuperior:
      return {v[0], -v[1], v[2]};
    default:
      // LPS itself, or a space without patient meaning (scanner-xyz, 3D-right/left-handed).
      return {v[0], v[1], v[2]};
  }
}

// What teem will open, found before teem opens anything: teem's header-only pass already
// fopen()s detached data files, and fopen() on a FIFO blocks forever.
struct NrrdLayout {
  size_t header_bytes = 0;              // where attached data begins (after the blank line)
  std::vector<std::string> data_files;  // detached data files; empty when attached
};

// teem would expand the format with sprintf, so only a plain "%d" (with optional width and zero
// padding) is passed on.
bool safe_number_format(const std::string& format) {
  const auto pct = format.find('%');
  if (pct == std::string::npos || format.find('%', pct + 1) != std::string::npos) return false;
  size_t i = pct + 1;
  while (i < format.size() && std::isdigit(static_cast<unsigned char>(format[i]))) ++i;
  return i < format.size() && format[i] == 'd' && i - pct <= 4;
}

std::vector<std::string> numbered_names(const std::string& path, const std::vector<long long>& n,
                                        const std::string& format) {
  const long long min = n[0], max = n[1], step = n[2];
  if (step == 0 || (max - min) / step < 0) {
    fail(path, "the data file range " + std::to_string(min) + " " + std::to_string(max) + " " +
                   std::to_string(step) + " names no file");
  }
  const long long count = (max - min) / step + 1;
  if (count > 100000) fail(path, "the data file pattern names more than 100000 files");
  std::vector<std::string> names;
  for (long long k = 0; k < count; ++k) {
    char name[4096];
    std::snprintf(name, sizeof name, format.c_str(), static_cast<int>(min + k * step));
    names.emplace_back(name);
  }
  return names;
}

NrrdLayout scan_layout(const std::string& path) {
  constexpr size_t kMaxHeaderBytes = 1 << 20;
  NrrdLayout layout;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t consumed = 0;
  bool list = false;
  std::vector<std::string> names;
  while (consumed < kMaxHeaderBytes && std::getline(in, line)) {
    consumed += line.size() + (in.eof() ? 0 : 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (list) {
      // "data file: LIST": every further line of the header file names one data file.
      if (!trim(line).empty()) names.emplace_back(trim(line));
      continue;
    }
    if (line.empty()) break;
    if (consumed == line.size() + 1 && line.rfind("NRRD", 0) != 0) return layout;  // teem reports
    // teem matches field names without regard to case; "key:=value" lines are not fields.
    const auto colon = line.find(':');
    if (colon == std::string::npos || line.compare(colon, 2, ":=") == 0) continue;
    const std::string field = lower(trim(std::string_view(line).substr(0, colon)));
    if (field != "data file" && field != "datafile") continue;
    const std::string value(trim(std::string_view(line).substr(colon + 1)));
    if (value.empty()) continue;
    const auto parts = split(value, " \t");
    if (parts[0] == "LIST") {
      list = true;
    } else if (parts.size() >= 4 && value.find('%') != std::string::npos) {
      const std::string format(parts[0]);
      if (!safe_number_format(format)) {
        fail(path, "the data file pattern '" + format + "' must hold exactly one %d");
      }
      std::vector<long long> range;
      for (size_t i = 1; i < 4; ++i) {
        const auto v = parse_int(parts[i]);
        if (!v || std::abs(*v) > (1LL << 30)) {
          fail(path, "the data file line '" + value + "' has a bad number range");
        }
        range.push_back(*v);
      }
      names = numbered_names(path, range, format);
    } else {
      names.push_back(value);
    }
    if (!list) break;
  }
  layout.header_bytes = consumed;
  for (const auto& name : names) {
    if (name == "-") fail(path, "reading voxel data from standard input is not supported");
    layout.data_files.push_back(name.front() == '/' ? name : dir_name(path) + "/" + name);
  }
  return layout;
}

uintmax_t file_bytes(const std::string& file) {
  struct stat st {};
  return ::stat(file.c_str(), &st) == 0 ? static_cast<uintmax_t>(st.st_size) : 0;
}

// The sizes the header promises against what the files hold, before the data buffer is
// allocated: a header that promises gigabytes over a small file is refused without costing them,
// and bytes after raw data (the header does not match the data) are refused, as MetaImage does.
void check_data_sizes(const std::string& path, const NrrdLayout& layout, const NrrdIoState& nio,
                      double bytes) {
  const bool attached = layout.data_files.empty();
  const std::vector<std::string> files =
      attached ? std::vector<std::string>{path} : layout.data_files;
  const double per_file = bytes / static_cast<double>(files.size());
  // lineSkip and a negative byteSkip ("data at the end") place the data where only teem can tell.
  const bool known_start = nio.lineSkip == 0 && nio.byteSkip >= 0 && nio.dataFSkip == nullptr;
  for (const auto& file : files) {
    const double skip = (attached ? static_cast<double>(layout.header_bytes) : 0.0) +
                        (known_start ? static_cast<double>(nio.byteSkip) : 0.0);
    const double have = static_cast<double>(file_bytes(file)) - skip;
    const std::string name = attached ? std::string("the file") : "the data file " + file;
    if (nio.encoding == nrrdEncodingRaw) {
      if (have < per_file) {
        fail(path, "the NRRD voxel data is truncated: the header promises " +
                       format_double(per_file) + " bytes in " + name + ", which holds " +
                       format_double(std::max(have, 0.0)));
      }
      if (known_start && have > per_file) {
        fail(path, name + " holds " + format_double(have - per_file) +
                       " bytes after the voxel data the header declares (the header does not "
                       "match the data)");
      }
    } else if (nio.encoding == nrrdEncodingGzip && (have + 64.0) * 1032.0 < per_file) {
      // Deflate expands at most about 1032:1.
      fail(path, "the NRRD voxel data is truncated: the header promises " +
                     format_double(per_file) + " bytes, more than " + name +
                     " can hold compressed");
    }
  }
}

}  // namespace

void NrrdDeleter::operator()(Nrrd* n) const {
  if (borrowed) n->data = nullptr;
  nrrdNuke(n);
}

struct NrrdIoStateDeleter {
  void operator()(NrrdIoState* n) const { nrrdIoStateNix(n); }
};

NrrdPtr load_nrrd(const std::string& path, const NrrdDataTarget& into) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    fail(path, std::filesystem::exists(path, ec) ? "not a regular file" : "no such file");
  }
  // teem's only stderr output is these verbose-I/O notes; its errors come through biff.
  nrrdStateVerboseIO = 0;
  const NrrdLayout layout = scan_layout(path);
  for (const auto& file : layout.data_files) require_regular_data_file(path, file);
  NrrdPtr nrrd(nrrdNew());
  // Header first, then the data into a buffer of ours: teem reuses nrrd->data when its size
  // matches, and its own calloc'd buffer would be first-touched in small pages (buffer.hpp).
  {
    std::unique_ptr<NrrdIoState, NrrdIoStateDeleter> header_only(nrrdIoStateNew());
    header_only->skipData = AIR_TRUE;
    if (nrrdLoad(nrrd.get(), path.c_str(), header_only.get()) != 0) fail(path, teem_error());
    double promised = static_cast<double>(nrrdElementSize(nrrd.get()));
    for (unsigned a = 0; a < nrrd->dim; ++a) promised *= static_cast<double>(nrrd->axis[a].size);
    check_data_sizes(path, layout, *header_only, promised);
  }
  const size_t bytes = nrrdElementNumber(nrrd.get()) * nrrdElementSize(nrrd.get());
  if (nrrd->dim == 3) {
    const glm::ivec3 dims(static_cast<int>(nrrd->axis[0].size),
                          static_cast<int>(nrrd->axis[1].size),
                          static_cast<int>(nrrd->axis[2].size));
    check_read_memory(path, dims, static_cast<double>(bytes));
  }
  if (into && nrrd->data == nullptr && bytes > 0) {
    if (void* target = into(*nrrd, bytes)) {
      nrrd->data = target;
      nrrd.get_deleter().borrowed = true;
    }
  }
  if (nrrd->data == nullptr && bytes > 0) nrrd->data = allocate_bytes(bytes).release();
  const void* given = nrrd->data;
  if (nrrdLoad(nrrd.get(), path.c_str(), nullptr) != 0) fail(path, teem_error());
  // teem keeps a buffer of the right size; had it replaced ours, it would have freed it.
  if (nrrd.get_deleter().borrowed && nrrd->data != given) {
    throw std::logic_error(path + ": teem did not read into the buffer it was given");
  }
  if (nrrd->data == nullptr) fail(path, "the NRRD holds no voxel data");
  if (nrrd->dim != 3) {
    fail(path, "is a " + std::to_string(nrrd->dim) + "-D NRRD; only 3-D volumes are supported");
  }
  for (unsigned a = 0; a < 3; ++a) {
    const int kind = nrrd->axis[a].kind;
    if (kind != nrrdKindUnknown && kind != nrrdKindDomain && kind != nrrdKindSpace) {
      fail(path, "axis " + std::to_string(a) + " is not a spatial axis (kind '" +
                     airEnumStr(nrrdKind, kind) + "'); only scalar 3-D volumes are supported");
    }
  }
  for (unsigned a = 0; a < nrrd->spaceDim; ++a) {
    const char* unit = nrrd->spaceUnits[a];
    if (unit != nullptr && *unit != '\0' && std::string(unit) != "mm") {
      fail(path, std::string("space units '") + unit + "' are not supported; use mm");
    }
  }
  return nrrd;
}

NrrdGeometry nrrd_geometry(const Nrrd* nrrd, const std::string& path) {
  NrrdGeometry g;
  g.type = scalar_of(nrrd->type, path);
  for (unsigned a = 0; a < 3; ++a) {
    if (nrrd->axis[a].size == 0 || nrrd->axis[a].size > (1u << 30)) {
      fail(path, "axis " + std::to_string(a) + " has an invalid size");
    }
    g.grid.dims[a] = static_cast<int>(nrrd->axis[a].size);
    double spacing = 1.0;
    double dir[NRRD_SPACE_DIM_MAX];
    const int status = nrrdSpacingCalculate(nrrd, a, &spacing, dir);
    switch (status) {
      case nrrdSpacingStatusDirection: {
        if (nrrd->spaceDim != 3) {
          fail(path, "space directions are not 3-D (space dimension " +
                         std::to_string(nrrd->spaceDim) + ")");
        }
        g.grid.axis_dir[a] = to_lps(nrrd->space, dir);
        g.grid.spacing[a] = spacing;
        break;
      }
      case nrrdSpacingStatusScalarNoSpace:
      case nrrdSpacingStatusScalarWithSpace:
        // A negative spacing means the axis runs backwards.
        g.grid.axis_dir[a] = glm::dvec3(0.0);
        g.grid.axis_dir[a][static_cast<int>(a)] = spacing < 0.0 ? -1.0 : 1.0;
        g.grid.spacing[a] = std::abs(spacing);
        break;
      case nrrdSpacingStatusNone:
        // No spacing at all: 1 mm, as ITK and 3D Slicer assume.
        g.grid.spacing[a] = 1.0;
        break;
      default:
        fail(path, "the spacing of axis " + std::to_string(a) + " cannot be determined");
    }
  }
  if (nrrd->spaceDim == 3) {
    bool has_origin = true;
    for (unsigned c = 0; c < 3; ++c) has_origin = has_origin && std::isfinite(nrrd->spaceOrigin[c]);
    if (has_origin) g.grid.origin = to_lps(nrrd->space, nrrd->spaceOrigin);
  }
  return g;
}

std::string key_value(const Nrrd* nrrd, const char* key) {
  char* v = nrrdKeyValueGet(nrrd, key);
  if (v == nullptr) return {};
  std::string out = v;
  if (!nrrdStateKeyValueReturnInternalPointers) std::free(v);
  return out;
}

}  // namespace detail

Volume read_nrrd(const std::string& path, const ReadOptions& options) {
  const detail::Rescale rescale = detail::chosen_rescale(options, {});
  // int16 samples in Volume order with no rescale are the Volume's own bytes: teem reads them
  // straight into it.
  Volume direct;
  auto nrrd = detail::load_nrrd(path, [&](const Nrrd& header, size_t bytes) -> void* {
    if (header.type != nrrdTypeShort || header.dim != 3 || !rescale.is_identity()) return nullptr;
    const detail::NrrdGeometry g = detail::nrrd_geometry(&header, path);
    const detail::AxisMap map = detail::map_to_world_axes(g.grid, path);
    if (!map.identity) return nullptr;
    direct = detail::make_volume(map);
    if (direct.hu.size() * sizeof(int16_t) != bytes) return nullptr;
    return direct.hu.data();
  });
  if (nrrd.get_deleter().borrowed) {
    direct.validate(path);
    return direct;
  }
  const detail::NrrdGeometry g = detail::nrrd_geometry(nrrd.get(), path);
  const detail::AxisMap map = detail::map_to_world_axes(g.grid, path);
  Volume volume = detail::convert_volume(nrrd->data, g.type, map, g.grid.dims, rescale, path);
  volume.validate(path);
  return volume;
}

}  // namespace leapcast::io
