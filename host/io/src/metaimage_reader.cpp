// MetaImage (.mha with the data after the header, .mhd with a separate data file).
//
// Hand-written: Debian ships MetaIO only inside ITK (libinsighttoolkit), far too heavy a
// dependency for one text header. The parser accepts the subset that scanners, ITK and 3D Slicer
// write for a scalar 3-D image and refuses everything else with the key it could not honour.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "buffer.hpp"
#include "io_util.hpp"
#include "leapcast/io/volume_io.hpp"
#include "orientation.hpp"
#include "voxel_convert.hpp"

namespace leapcast::io {

namespace {

using detail::fail;

// A text header is short; anything longer is not a MetaImage header.
constexpr size_t kMaxHeaderBytes = 1 << 20;

struct MetaHeader {
  std::optional<int> ndims;
  std::optional<glm::ivec3> dims;
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  std::array<double, 9> matrix{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::optional<detail::Scalar> type;
  bool msb = false;
  bool compressed = false;
  std::optional<long long> compressed_size;
  long long header_size = 0;
  bool header_size_given = false;
  std::string data_file;
  std::streamoff data_start = 0;
};

bool parse_bool(const std::string& path, const std::string& key, const std::string& value) {
  const std::string v = detail::lower(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  fail(path, key + " must be True or False, is '" + value + "'");
}

std::vector<double> parse_numbers(const std::string& path, const std::string& key,
                                  const std::string& value, size_t count) {
  std::vector<double> out;
  for (auto part : detail::split(value, " \t")) {
    auto v = detail::parse_double(part);
    if (!v) fail(path, key + " has a value that is not a number: '" + value + "'");
    out.push_back(*v);
  }
  if (out.size() != count) {
    fail(path, key + " needs " + std::to_string(count) + " numbers, has '" + value + "'");
  }
  return out;
}

detail::Scalar parse_type(const std::string& path, const std::string& value) {
  static const std::pair<const char*, detail::Scalar> kTypes[] = {
      {"MET_CHAR", detail::Scalar::i8},   {"MET_UCHAR", detail::Scalar::u8},
      {"MET_SHORT", detail::Scalar::i16}, {"MET_USHORT", detail::Scalar::u16},
      {"MET_INT", detail::Scalar::i32},   {"MET_UINT", detail::Scalar::u32},
      {"MET_LONG", detail::Scalar::i32},  {"MET_ULONG", detail::Scalar::u32},
      {"MET_FLOAT", detail::Scalar::f32}, {"MET_DOUBLE", detail::Scalar::f64},
  };
  for (const auto& [name, type] : kTypes) {
    if (value == name) return type;
  }
  fail(path, "ElementType " + value +
                 " is not supported (use MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, MET_INT, "
                 "MET_UINT, MET_FLOAT or MET_DOUBLE)");
}

MetaHeader parse_header(const std::string& path, std::ifstream& in) {
  MetaHeader h;
  std::string line;
  size_t consumed = 0;
  int line_no = 0;
  bool saw_data_file = false;
  while (!saw_data_file) {
    if (!std::getline(in, line)) {
      fail(path,
           line_no == 0 ? "is empty" : "the MetaImage header ends without an ElementDataFile line");
    }
    ++line_no;
    consumed += line.size() + 1;
    if (consumed > kMaxHeaderBytes) fail(path, "not a MetaImage header (no ElementDataFile line)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (char c : line) {
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
        fail(path, "line " + std::to_string(line_no) +
                       " of the header holds binary bytes; not a MetaImage header");
      }
    }
    if (detail::trim(line).empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      fail(path, (h.ndims || h.dims || h.type ? std::string() : "not a MetaImage header: ") +
                     "line " + std::to_string(line_no) + " of the header is not 'Key = Value'");
    }
    const std::string key(detail::trim(std::string_view(line).substr(0, eq)));
    const std::string value(detail::trim(std::string_view(line).substr(eq + 1)));
    const std::string k = detail::lower(key);
    if (k == "objecttype") {
      if (detail::lower(value) != "image") {
        fail(path, "ObjectType is '" + value + "'; only Image is supported");
      }
    } else if (k == "ndims") {
      auto n = detail::parse_int(value);
      if (!n) fail(path, "NDims is not a number: '" + value + "'");
      if (*n != 3) fail(path, "NDims is " + value + "; only 3-D images are supported");
      h.ndims = 3;
    } else if (k == "dimsize") {
      const auto v = parse_numbers(path, key, value, 3);
      glm::ivec3 d;
      for (int a = 0; a < 3; ++a) {
        if (v[a] < 1 || v[a] > (1 << 30) || v[a] != static_cast<int>(v[a])) {
          fail(path, "DimSize must be three positive whole numbers, is '" + value + "'");
        }
        d[a] = static_cast<int>(v[a]);
      }
      h.dims = d;
    } else if (k == "elementspacing") {
      const auto v = parse_numbers(path, key, value, 3);
      for (int a = 0; a < 3; ++a) {
        if (v[a] <= 0.0) fail(path, "ElementSpacing must be positive, is '" + value + "'");
        h.spacing[a] = v[a];
      }
    } else if (k == "offset" || k == "position" || k == "origin") {
      const auto v = parse_numbers(path, key, value, 3);
      h.origin = {v[0], v[1], v[2]};
    } else if (k == "transformmatrix" || k == "rotation" || k == "orientation") {
      const auto v = parse_numbers(path, key, value, 9);
      std::copy(v.begin(), v.end(), h.matrix.begin());
    } else if (k == "elementtype") {
      h.type = parse_type(path, value);
    } else if (k == "elementnumberofchannels") {
      if (value != "1") {
        fail(path, "ElementNumberOfChannels is " + value + "; only scalar images are supported");
      }
    } else if (k == "elementbyteordermsb" || k == "binarydatabyteordermsb") {
      h.msb = parse_bool(path, key, value);
    } else if (k == "binarydata") {
      if (!parse_bool(path, key, value)) {
        fail(path, "BinaryData = False (ASCII voxel data) is not supported");
      }
    } else if (k == "compresseddata") {
      h.compressed = parse_bool(path, key, value);
    } else if (k == "compresseddatasize") {
      auto n = detail::parse_int(value);
      if (!n || *n < 0) fail(path, "CompressedDataSize is invalid: '" + value + "'");
      h.compressed_size = *n;
    } else if (k == "headersize") {
      auto n = detail::parse_int(value);
      if (!n || *n < -1) fail(path, "HeaderSize is invalid: '" + value + "'");
      h.header_size = *n;
      h.header_size_given = true;
    } else if (k == "elementdatafile") {
      if (value.empty()) fail(path, "ElementDataFile is empty");
      if (value == "LIST" || value.find('%') != std::string::npos ||
          value.find(' ') != std::string::npos) {
        fail(path, "ElementDataFile '" + value +
                       "' (a list or pattern of slice files) is not supported; use LOCAL or one "
                       "data file");
      }
      h.data_file = value;
      saw_data_file = true;
    }
    // Other keys (Comment, AnatomicalOrientation, CenterOfRotation, ElementSize, ...) do not
    // change the voxels or their placement.
  }
  h.data_start = in.tellg();
  if (!h.ndims) fail(path, "the MetaImage header has no NDims line");
  if (!h.dims) fail(path, "the MetaImage header has no DimSize line");
  if (!h.type) fail(path, "the MetaImage header has no ElementType line");
  return h;
}

detail::ByteBuffer read_bytes(const std::string& data_path, std::streamoff offset, size_t size,
                              const std::string& path) {
  std::ifstream in(data_path, std::ios::binary);
  if (!in) fail(path, "cannot open the data file " + data_path);
  in.seekg(offset);
  detail::ByteBuffer bytes = detail::allocate_bytes(size);
  if (!in.read(reinterpret_cast<char*>(bytes.get()), static_cast<std::streamsize>(size))) {
    fail(path, "cannot read the voxel data from " + data_path);
  }
  return bytes;
}

void inflate_into(const unsigned char* packed, size_t packed_size, void* dst, size_t expected,
                  const std::string& path) {
  z_stream zs{};
  // 15 + 32: accept both the zlib wrapper MetaIO writes and a gzip wrapper.
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(path, "zlib could not start decompressing");
  auto* out = static_cast<Bytef*>(dst);
  // z_stream counts in uInt: feed and drain at most 1 GiB at a time.
  constexpr size_t kChunk = size_t{1} << 30;
  size_t in_pos = 0;
  size_t out_pos = 0;
  unsigned char spill[1];
  std::string problem;
  for (;;) {
    if (zs.avail_in == 0 && in_pos < packed_size) {
      const size_t n = std::min(kChunk, packed_size - in_pos);
      zs.next_in = const_cast<Bytef*>(packed + in_pos);
      zs.avail_in = static_cast<uInt>(n);
      in_pos += n;
    }
    // Once the buffer is full, offer one spare byte: if zlib fills it the data is too long.
    const bool full = out_pos == expected;
    zs.next_out = full ? spill : out + out_pos;
    zs.avail_out = full ? 1u : static_cast<uInt>(std::min(kChunk, expected - out_pos));
    const uInt room = zs.avail_out;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    const size_t wrote = room - zs.avail_out;
    if (full && wrote > 0) {
      problem = "the compressed data holds more voxels than DimSize and ElementType say";
      break;
    }
    out_pos += wrote;
    if (rc == Z_STREAM_END) {
      if (out_pos != expected) {
        problem = "the compressed voxel data is too short: it inflates to " +
                  std::to_string(out_pos) + " of " + std::to_string(expected) + " bytes";
      }
      break;
    }
    if (rc == Z_BUF_ERROR) {
      problem = "the compressed voxel data is truncated: it inflates to " +
                std::to_string(out_pos) + " of " + std::to_string(expected) + " bytes";
      break;
    }
    if (rc != Z_OK) {
      problem = "the compressed voxel data is corrupt (zlib: " +
                std::string(zs.msg != nullptr ? zs.msg : "error") + ")";
      break;
    }
  }
  inflateEnd(&zs);
  if (!problem.empty()) fail(path, problem);
}

template <typename T>
void swap_bytes(T* data, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    auto* b = reinterpret_cast<unsigned char*>(data + i);
    std::reverse(b, b + sizeof(T));
  }
}

}  // namespace

Volume read_metaimage(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  const MetaHeader h = parse_header(path, in);
  in.close();

  const glm::ivec3 dims = *h.dims;
  const detail::Scalar type = *h.type;
  const size_t count =
      static_cast<size_t>(dims.x) * static_cast<size_t>(dims.y) * static_cast<size_t>(dims.z);
  const size_t expected = count * detail::scalar_size(type);

  std::string data_path = path;
  std::streamoff offset = h.data_start;
  if (h.data_file == "LOCAL") {
    if (h.header_size_given && h.header_size != 0) {
      fail(path, "HeaderSize with ElementDataFile = LOCAL is not supported");
    }
  } else {
    data_path =
        h.data_file.front() == '/' ? h.data_file : detail::dir_name(path) + "/" + h.data_file;
    offset = h.header_size >= 0 ? h.header_size : 0;
  }
  detail::require_regular_data_file(path, data_path);
  const auto file_size = std::filesystem::file_size(data_path, ec);
  if (ec) fail(path, "cannot open the data file " + data_path + ": " + ec.message());
  if (h.header_size == -1) {
    if (h.compressed) fail(path, "HeaderSize = -1 cannot be used with compressed data");
    if (file_size < expected) {
      fail(path, "the data file " + data_path + " is shorter than DimSize and ElementType need");
    }
    offset = static_cast<std::streamoff>(file_size - expected);
  }
  if (static_cast<uintmax_t>(offset) > file_size) {
    fail(path, "the voxel data would start past the end of " + data_path);
  }
  const size_t available = static_cast<size_t>(file_size - static_cast<uintmax_t>(offset));

  detail::ByteBuffer raw;
  if (h.compressed) {
    size_t packed_size = available;
    if (h.compressed_size) {
      if (static_cast<size_t>(*h.compressed_size) > available) {
        fail(path, "the compressed data is truncated: CompressedDataSize is " +
                       std::to_string(*h.compressed_size) + " bytes, the file holds " +
                       std::to_string(available));
      }
      packed_size = static_cast<size_t>(*h.compressed_size);
    }
    // Deflate expands at most about 1032:1: a header promising more is refused before its
    // buffer is allocated.
    if (static_cast<double>(expected) > (static_cast<double>(packed_size) + 64.0) * 1032.0) {
      fail(path, "the compressed data is truncated: DimSize and ElementType need " +
                     std::to_string(expected) + " bytes, more than " + std::to_string(packed_size) +
                     " compressed bytes can hold");
    }
    // After the checks that the file can hold the data, which name the real problem.
    detail::check_read_memory(path, dims, static_cast<double>(expected));
    const auto packed = read_bytes(data_path, offset, packed_size, path);
    raw = detail::allocate_bytes(expected);
    inflate_into(packed.get(), packed_size, raw.get(), expected, path);
  } else {
    if (available != expected) {
      fail(path,
           "DimSize " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
               std::to_string(dims.z) + " of " + std::to_string(detail::scalar_size(type)) +
               "-byte samples needs " + std::to_string(expected) + " bytes of voxel data, but " +
               data_path + " holds " + std::to_string(available) +
               (available < expected ? " (truncated)" : " (the header does not match the data)"));
    }
    detail::check_read_memory(path, dims, static_cast<double>(expected));
    raw = read_bytes(data_path, offset, expected, path);
  }

  if (h.msb != (std::endian::native == std::endian::big)) {
    detail::visit_scalar(type, [&](auto zero) {
      using T = decltype(zero);
      swap_bytes(reinterpret_cast<T*>(raw.get()), count);
    });
  }

  detail::FileGrid grid;
  grid.dims = dims;
  grid.spacing = h.spacing;
  grid.origin = h.origin;
  // ITK's convention: row a of TransformMatrix is the world direction of image axis a.
  for (int a = 0; a < 3; ++a) {
    grid.axis_dir[a] = {h.matrix[3 * a], h.matrix[3 * a + 1], h.matrix[3 * a + 2]};
  }
  const detail::AxisMap map = detail::map_to_world_axes(grid, path);
  Volume volume =
      detail::convert_volume(raw.get(), type, map, dims, detail::chosen_rescale(options, {}), path);
  volume.validate(path);
  return volume;
}

}  // namespace leapcast::io
