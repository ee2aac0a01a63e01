// Writing a file so that the target name only ever holds a complete file: the bytes go to a
// hidden temporary beside the target, which is renamed over it on commit and deleted otherwise.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace leapcast::io::detail {

class AtomicFile {
 public:
  explicit AtomicFile(std::string target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  // Flushes, closes and renames onto the target. After a throw the temporary is gone.
  void commit();

  const std::string& target() const { return target_; }

 private:
  void discard();

  std::string target_;
  std::string temp_;
  std::FILE* file_ = nullptr;
};

enum class Deflate { none, gzip, zlib };

// A byte stream into an AtomicFile, optionally deflated (gzip wrapper for NRRD and .nii.gz, zlib
// wrapper for MetaImage). Large writes are compressed in chunks so memory stays bounded.
class OutputStream {
 public:
  OutputStream(AtomicFile& file, Deflate deflate, int level);
  ~OutputStream();
  OutputStream(const OutputStream&) = delete;
  OutputStream& operator=(const OutputStream&) = delete;

  void write(const void* data, size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  // Ends the compressed stream; must be called before the file is committed.
  void finish();

 private:
  void pump(const void* data, size_t size, bool last);

  AtomicFile& file_;
  Deflate deflate_;
  void* stream_ = nullptr;  // z_stream, kept opaque so zlib.h stays out of this header
  std::vector<unsigned char> out_;
  bool finished_ = false;
};

// zlib level used when a caller asks for compression: level 1 is several times faster than the
// default 6 and loses only a few percent of ratio on CT data.
inline constexpr int kDeflateLevel = 1;

}  // namespace leapcast::io::detail
