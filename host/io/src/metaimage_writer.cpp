// MetaImage writer: .mha (header and data in one file) or .mhd plus a .raw / .zraw data file,
// in the form ITK writes, so ITK, 3D Slicer and our reader all accept it.
#include <zlib.h>

#include <bit>
#include <cstdio>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "io_util.hpp"
#include "leapcast/io/volume_io.hpp"

namespace leapcast::io {

namespace {

using detail::fail;
using detail::format_double;

// MetaImage needs CompressedDataSize in the header, before the data, so the data is deflated
// into memory first.
std::vector<unsigned char> deflate_to_memory(const void* data, size_t size,
                                             const std::string& path) {
  z_stream zs{};
  if (deflateInit(&zs, detail::kDeflateLevel) != Z_OK)
    fail(path, "zlib could not start compressing");
  std::vector<unsigned char> out;
  constexpr size_t kChunk = size_t{1} << 30;
  const auto* in = static_cast<const Bytef*>(data);
  size_t in_pos = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (zs.avail_in == 0 && in_pos < size) {
      const size_t n = std::min(kChunk, size - in_pos);
      zs.next_in = const_cast<Bytef*>(in + in_pos);
      zs.avail_in = static_cast<uInt>(n);
      in_pos += n;
    }
    const size_t old = out.size();
    out.resize(old + (1 << 20));
    zs.next_out = out.data() + old;
    zs.avail_out = 1 << 20;
    rc = deflate(&zs, in_pos == size && zs.avail_in == 0 ? Z_FINISH : Z_NO_FLUSH);
    out.resize(out.size() - zs.avail_out);
    if (rc == Z_STREAM_ERROR) {
      deflateEnd(&zs);
      fail(path, "zlib compression failed");
    }
  }
  deflateEnd(&zs);
  return out;
}

std::string header_text(const Volume& v, bool compressed, size_t compressed_size,
                        const std::string& data_file) {
  std::string h;
  h += "ObjectType = Image\n";
  h += "NDims = 3\n";
  h += "BinaryData = True\n";
  h += std::string("BinaryDataByteOrderMSB = ") +
       (std::endian::native == std::endian::big ? "True" : "False") + "\n";
  h += std::string("CompressedData = ") + (compressed ? "True" : "False") + "\n";
  if (compressed) h += "CompressedDataSize = " + std::to_string(compressed_size) + "\n";
  h += "TransformMatrix = 1 0 0 0 1 0 0 0 1\n";
  h += "Offset = " + format_double(v.origin_mm.x) + " " + format_double(v.origin_mm.y) + " " +
       format_double(v.origin_mm.z) + "\n";
  h += "CenterOfRotation = 0 0 0\n";
  // ITK's name for identity axes in LPS (each letter says where the axis comes from).
  h += "AnatomicalOrientation = RAI\n";
  h += "ElementSpacing = " + format_double(v.spacing_mm.x) + " " + format_double(v.spacing_mm.y) +
       " " + format_double(v.spacing_mm.z) + "\n";
  h += "DimSize = " + std::to_string(v.dims.x) + " " + std::to_string(v.dims.y) + " " +
       std::to_string(v.dims.z) + "\n";
  h += "ElementType = MET_SHORT\n";
  h += "ElementDataFile = " + data_file + "\n";
  return h;
}

}  // namespace

void write_metaimage(const Volume& volume, const std::string& path, Compression compression) {
  detail::check_writable(volume, path);
  const bool detached = detail::ends_with_ci(path, ".mhd");
  if (!detached && !detail::ends_with_ci(path, ".mha")) {
    fail(path, "a MetaImage file must end in .mha or .mhd");
  }
  const bool compressed = compression == Compression::gzip;
  const void* data = volume.hu.data();
  size_t size = volume.hu.size() * sizeof(int16_t);
  std::vector<unsigned char> packed;
  if (compressed) {
    packed = deflate_to_memory(data, size, path);
    data = packed.data();
    size = packed.size();
  }
  if (detached) {
    const std::string data_path = path.substr(0, path.size() - 4) + (compressed ? ".zraw" : ".raw");
    detail::AtomicFile data_file(data_path);
    data_file.write(data, size);
    detail::AtomicFile header(path);
    header.write(header_text(volume, compressed, size, detail::base_name(data_path)));
    data_file.commit();
    try {
      header.commit();
    } catch (...) {
      std::remove(data_path.c_str());
      throw;
    }
    return;
  }
  detail::AtomicFile file(path);
  file.write(header_text(volume, compressed, size, "LOCAL"));
  file.write(data, size);
  file.commit();
}

void write_metaimage(const Volume& volume, const std::string& path) {
  write_metaimage(volume, path, Compression::none);
}

}  // namespace leapcast::io
