// Writing outputs so that nothing a user had is destroyed and no failed write looks like success.
//
// Every output of every command goes through AtomicFile (OpenImageIO images are encoded into
// memory first and then written through it too), so one place decides what a path may become:
//  - a regular file or a missing name: the bytes go to a hidden temporary beside the target,
//    `.<name>.tmp-<pid>-<n>`, renamed over the target only once written, flushed and closed;
//  - a character device or a FIFO (`/dev/null`, `/dev/stdout`, a named pipe), and any path under
//    /dev (but /dev/shm) or /proc: written in place, so the node itself is never replaced; a
//    failed write (e.g. `/dev/full`) is still an error;
//  - a folder, a socket or a block device: refused with one line before anything is written.
// Live temporaries are removed if the process is stopped by SIGINT or SIGTERM (the signal is then
// re-raised), and creating a file sweeps the temporaries that dead processes left beside it.
// See docs/reliability.md.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace leapcast::io {

enum class OutputKind {
  file,    // regular file or missing name: temporary + rename
  stream,  // character device, FIFO or a /dev, /proc name: written in place
};

// How `path` will be written. Throws InputError naming the path when it cannot be an output: a
// folder, a socket, a block device, an empty name, or a name whose folder does not exist.
OutputKind output_kind(const std::string& path);

class AtomicFile {
 public:
  explicit AtomicFile(std::string target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flushes, closes and (for a file) renames onto the target. After a throw nothing is left: the
  // temporary is removed and the target is as it was.
  void commit();

  const std::string& target() const { return target_; }
  OutputKind kind() const { return kind_; }

 private:
  void discard();

  std::string target_;
  std::string dest_;  // the regular file the rename replaces (the target, or what it links to)
  std::string temp_;  // empty for a stream
  OutputKind kind_ = OutputKind::file;
  std::FILE* file_ = nullptr;
  int slot_ = -1;  // entry in the signal-time cleanup registry
};

// True when `path` names the process's standard output: /dev/stdout, /dev/fd/1, or any name of
// the file or device stdout is open on. A command whose output goes there prints its summary
// line on stderr instead, so the output stream holds only the output's bytes.
bool names_standard_output(const std::string& path);

// Writes bytes to `path` through an AtomicFile.
void write_file(const std::string& path, std::string_view bytes);

// Removes temporaries `.<name>.tmp-<pid>-<n>` beside `target` whose process no longer exists.
// Returns how many were removed. AtomicFile calls it; exposed for tests and tools.
size_t sweep_stale_temps(const std::string& target);

// The outputs of one command, so that they are checked before any is written and a failed command
// leaves nothing new behind: add() checks a target at once (so a bad second output fails before
// the first is written) and folder() creates a folder, remembering what it made. Unless keep() is
// called, the destructor removes the files added that did not exist before (never a device or
// FIFO) and then the folders it created, if they are empty.
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Checks `path` with output_kind(); a folder this set has made or will make counts as existing.
  void add(const std::string& path);
  // Creates `dir` and its missing parents now. Refuses a path that exists and is not a folder.
  void folder(const std::string& dir);
  // The command succeeded: leave everything in place.
  void keep() { kept_ = true; }

 private:
  std::vector<std::string> new_files_;
  std::vector<std::string> made_folders_;  // outermost first
  bool kept_ = false;
};

}  // namespace leapcast::io
