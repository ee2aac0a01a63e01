#include "atomic_file.hpp"

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "io_util.hpp"
#include "leapcast/temp_files.hpp"

namespace leapcast::io {

namespace {

namespace fs = std::filesystem;
using detail::fail;

std::string folder_of(const std::string& target) {
  const auto slash = target.find_last_of('/');
  return slash == std::string::npos ? "" : target.substr(0, slash + 1);
}

std::string temp_prefix(const std::string& target) {
  std::string prefix = ".";
  prefix += detail::base_name(target);
  prefix += ".tmp-";
  return prefix;
}

std::string temp_name_for(const std::string& target) {
  static std::atomic<unsigned> counter{0};
  return folder_of(target) + temp_prefix(target) + std::to_string(::getpid()) + "-" +
         std::to_string(counter.fetch_add(1));
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// A name under /dev or /proc (directly, or through the symlinks /dev/stdout -> /proc/self/fd/1)
// is written in place even when it resolves to a regular file: `--stats /dev/stdout` with stdout
// redirected to a file must write into that open file, not rename a new one over its name.
bool names_a_system_node(const std::string& path) {
  fs::path p = fs::path(path);
  for (int hop = 0; hop < 40; ++hop) {
    std::error_code ec;
    const fs::path abs = fs::absolute(p, ec).lexically_normal();
    const std::string s = abs.string();
    // /dev/shm is an ordinary tmpfs for scratch files: those keep temp + rename.
    if (s.rfind("/dev/shm/", 0) == 0) return false;
    if (s.rfind("/dev/", 0) == 0 || s.rfind("/proc/", 0) == 0) return true;
    if (!fs::is_symlink(abs, ec)) return false;
    fs::path next = fs::read_symlink(abs, ec);
    if (ec) return false;
    p = next.is_absolute() ? next : abs.parent_path() / next;
  }
  return false;
}

// The descriptor that /dev/stdout, /dev/stderr, /dev/fd/N or /proc/self/fd/N names, or -1.
int inherited_descriptor(const std::string& path) {
  const std::string p = fs::path(path).lexically_normal().string();
  if (p == "/dev/stdin") return STDIN_FILENO;
  if (p == "/dev/stdout") return STDOUT_FILENO;
  if (p == "/dev/stderr") return STDERR_FILENO;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (p.size() > prefix.size() && p.compare(0, prefix.size(), prefix) == 0 &&
        all_digits(std::string_view(p).substr(prefix.size())) && p.size() - prefix.size() < 9) {
      return std::stoi(p.substr(prefix.size()));
    }
  }
  return -1;
}

}  // namespace

bool names_standard_output(const std::string& path) {
  if (inherited_descriptor(path) == STDOUT_FILENO) return true;
  // Any other name for the same open file (a tty, /proc/<pid>/fd/1, the file stdout goes to).
  struct stat out {
  }, st{};
  if (::fstat(STDOUT_FILENO, &out) != 0 || ::stat(path.c_str(), &st) != 0) return false;
  return out.st_dev == st.st_dev && out.st_ino == st.st_ino;
}

OutputKind output_kind(const std::string& path) {
  if (path.empty() || path.back() == '/') fail(path, "not a file name");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return OutputKind::stream;
    if (S_ISDIR(st.st_mode)) fail(path, "is a folder, not a file");
    if (S_ISSOCK(st.st_mode)) fail(path, "is a socket; refusing to write to it");
    if (S_ISBLK(st.st_mode)) fail(path, "is a block device; refusing to write to it");
    if (!S_ISREG(st.st_mode)) fail(path, "is not a regular file; refusing to write to it");
    if (!names_a_system_node(path)) return OutputKind::file;
    // Kernel settings under /proc are not outputs; only a descriptor's name there is.
    std::error_code ec;
    const std::string abs = fs::absolute(path, ec).lexically_normal().string();
    if (abs.rfind("/proc/", 0) == 0 && inherited_descriptor(path) < 0) {
      fail(path, "is a kernel file under /proc; refusing to write to it");
    }
    return OutputKind::stream;
  }
  if (errno != ENOENT) fail(path, std::string("cannot write: ") + std::strerror(errno));
  const fs::path parent = fs::path(path).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    fail(path, fs::exists(dir, ec) ? "cannot create file: '" + dir + "' is not a folder"
                                   : "cannot create file: folder '" + dir + "' does not exist");
  }
  return OutputKind::file;
}

size_t sweep_stale_temps(const std::string& target) {
  const std::string folder = folder_of(target);
  const std::string prefix = temp_prefix(target);
  DIR* d = ::opendir(folder.empty() ? "." : folder.c_str());
  if (d == nullptr) return 0;
  size_t removed = 0;
  const pid_t self = ::getpid();
  while (const dirent* e = ::readdir(d)) {
    const std::string_view name = e->d_name;
    if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) continue;
    const std::string_view rest = name.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == std::string_view::npos || !all_digits(rest.substr(0, dash)) ||
        !all_digits(rest.substr(dash + 1)) || dash > 9) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(std::string(rest.substr(0, dash))));
    if (pid == self || pid <= 0) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    if (::unlink((folder + std::string(name)).c_str()) == 0) ++removed;
  }
  ::closedir(d);
  return removed;
}

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  kind_ = output_kind(target_);
  if (kind_ == OutputKind::stream) {
    // /dev/stdout and friends name a descriptor we already hold: write through a duplicate of
    // it, so a redirected file is appended at the shared offset, not reopened and overwritten.
    const int fd = inherited_descriptor(target_);
    if (fd >= 0) {
      if (fd == STDOUT_FILENO) std::fflush(stdout);
      const int copy = ::dup(fd);
      file_ = copy < 0 ? nullptr : ::fdopen(copy, "wb");
      if (file_ == nullptr && copy >= 0) ::close(copy);
      if (file_ == nullptr) fail(target_, std::string("cannot write: ") + std::strerror(errno));
      return;
    }
    // "w" on a character device or FIFO truncates nothing and replaces nothing.
    file_ = std::fopen(target_.c_str(), "wb");
    if (file_ == nullptr)
      fail(target_, std::string("cannot open for writing: ") + std::strerror(errno));
    return;
  }
  // A symlink to a regular file keeps the link and replaces the file it names, so the temporary
  // goes beside that file (a rename cannot cross file systems).
  dest_ = target_;
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(target_, ec))) {
    dest_ = fs::weakly_canonical(target_, ec).string();
    if (ec) fail(target_, "cannot resolve the link: " + ec.message());
  }
  sweep_stale_temps(dest_);
  temp_ = temp_name_for(dest_);
  // Registered before it exists, so a signal between open and registration cannot leave it.
  slot_ = register_temp(temp_);
  file_ = std::fopen(temp_.c_str(), "wbx");
  if (file_ == nullptr) {
    const int err = errno;
    unregister_temp(slot_);
    slot_ = -1;
    temp_.clear();
    fail(target_, std::string("cannot create file: ") + std::strerror(err));
  }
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
  unregister_temp(slot_);
  slot_ = -1;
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
  errno = 0;
  const bool flushed = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  int err = errno;
  const bool closed = std::fclose(file_) == 0;
  if (!closed && flushed) err = errno;
  file_ = nullptr;
  if (!flushed || !closed) {
    discard();
    fail(target_, std::string("write failed: ") + std::strerror(err != 0 ? err : EIO));
  }
  if (kind_ == OutputKind::stream) return;
  // The target may have become a special file since it was checked; never rename over one.
  struct stat st {};
  if (::lstat(dest_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    discard();
    fail(target_, "is no longer a regular file; refusing to replace it");
  }
  if (std::rename(temp_.c_str(), dest_.c_str()) != 0) {
    err = errno;
    discard();
    fail(target_, std::string("cannot rename the finished file into place: ") + std::strerror(err));
  }
  temp_.clear();
  unregister_temp(slot_);
  slot_ = -1;
}

void write_file(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

OutputSet::~OutputSet() {
  if (kept_) return;
  std::error_code ec;
  for (auto it = new_files_.rbegin(); it != new_files_.rend(); ++it) {
    if (fs::is_regular_file(fs::symlink_status(*it, ec))) fs::remove(*it, ec);
  }
  for (auto it = made_folders_.rbegin(); it != made_folders_.rend(); ++it) fs::remove(*it, ec);
}

void OutputSet::add(const std::string& path) {
  if (output_kind(path) == OutputKind::stream) return;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) new_files_.push_back(path);
}

void OutputSet::folder(const std::string& dir) {
  if (dir.empty()) return;
  fs::path p = fs::path(dir).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "out/" names "out"
  std::error_code ec;
  std::vector<fs::path> missing;
  while (!p.empty()) {
    const fs::file_status st = fs::status(p, ec);
    if (fs::is_directory(st)) break;
    if (fs::exists(st)) fail(p.string(), "exists and is not a folder");
    missing.push_back(p);
    const fs::path parent = p.parent_path();
    if (parent == p) break;
    p = parent;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      fail(it->string(), "cannot create folder: " + ec.message());
    }
    made_folders_.push_back(it->string());
  }
}

}  // namespace leapcast::io

namespace leapcast::io::detail {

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
