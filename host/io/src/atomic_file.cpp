#include "atomic_file.hpp"

#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "io_util.hpp"

namespace leapcast::io::detail {

namespace {

std::string temp_name_for(const std::string& target) {
  static std::atomic<unsigned> counter{0};
  const auto slash = target.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : target.substr(0, slash + 1);
  return folder + "." + base_name(target) + ".tmp-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter.fetch_add(1));
}

}  // namespace

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  if (target_.empty() || target_.back() == '/') fail(target_, "not a file name");
  temp_ = temp_name_for(target_);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (file_ == nullptr) fail(target_, std::string("cannot create file: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  discard();
}

void AtomicFile::discard() {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!temp_.empty()) {
    std::remove(temp_.c_str());
    temp_.clear();
  }
}

void AtomicFile::write(const void* data, size_t size) {
  if (file_ == nullptr) fail(target_, "write after the file was closed");
  if (size != 0 && std::fwrite(data, 1, size, file_) != size) {
    const int err = errno;
    discard();
    fail(target_, std::string("write failed: ") + std::strerror(err));
  }
}

void AtomicFile::commit() {
  if (file_ == nullptr) fail(target_, "commit after the file was closed");
  const bool flushed = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  int err = errno;
  const bool closed = std::fclose(file_) == 0;
  if (!closed && flushed) err = errno;
  file_ = nullptr;
  if (!flushed || !closed) {
    discard();
    fail(target_, std::string("write failed: ") + std::strerror(err));
  }
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    err = errno;
    discard();
    fail(target_, std::string("cannot rename the finished file into place: ") + std::strerror(err));
  }
  temp_.clear();
}

OutputStream::OutputStream(AtomicFile& file, Deflate deflate, int level)
    : file_(file), deflate_(deflate) {
  if (deflate_ == Deflate::none) return;
  auto* zs = new z_stream{};
  const int window_bits = deflate_ == Deflate::gzip ? 15 + 16 : 15;
  if (deflateInit2(zs, level, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    delete zs;
    fail(file_.target(), "zlib could not start a compressed stream");
  }
  stream_ = zs;
  out_.resize(1 << 20);
}

OutputStream::~OutputStream() {
  if (stream_ != nullptr) {
    auto* zs = static_cast<z_stream*>(stream_);
    deflateEnd(zs);
    delete zs;
  }
}

void OutputStream::write(const void* data, size_t size) {
  if (finished_) fail(file_.target(), "write after the stream was finished");
  if (deflate_ == Deflate::none) {
    file_.write(data, size);
    return;
  }
  // z_stream counts in uInt, so feed it at most 1 GiB at a time.
  const auto* bytes = static_cast<const unsigned char*>(data);
  constexpr size_t kChunk = size_t{1} << 30;
  while (size > 0) {
    const size_t n = size < kChunk ? size : kChunk;
    pump(bytes, n, false);
    bytes += n;
    size -= n;
  }
}

void OutputStream::finish() {
  if (finished_) return;
  if (deflate_ != Deflate::none) pump(nullptr, 0, true);
  finished_ = true;
}

void OutputStream::pump(const void* data, size_t size, bool last) {
  auto* zs = static_cast<z_stream*>(stream_);
  zs->next_in = const_cast<Bytef*>(static_cast<const Bytef*>(data));
  zs->avail_in = static_cast<uInt>(size);
  const int flush = last ? Z_FINISH : Z_NO_FLUSH;
  for (;;) {
    zs->next_out = out_.data();
    zs->avail_out = static_cast<uInt>(out_.size());
    const int rc = deflate(zs, flush);
    if (rc == Z_STREAM_ERROR) fail(file_.target(), "zlib compression failed");
    file_.write(out_.data(), out_.size() - zs->avail_out);
    if (last ? rc == Z_STREAM_END : (zs->avail_in == 0 && zs->avail_out != 0)) break;
  }
}

}  // namespace leapcast::io::detail
