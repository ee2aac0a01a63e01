// Helpers shared by the host/io tests: temporary folders, random volumes, file surgery, and a
// check that an InputError has the one-line message we promise.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "leapcast/volume.hpp"

namespace leapcast::io::test {

// A fresh folder under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  // Names of everything in the folder, sorted.
  std::vector<std::string> entries() const;

 private:
  std::string path_;
};

// A volume of pseudo-random HU covering the full int16 range at the extremes.
Volume random_volume(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin, uint32_t seed);

std::vector<uint8_t> read_bytes(const std::string& path);
void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes);
void write_text(const std::string& path, const std::string& text);
// Cuts a file to `size` bytes.
void truncate_file(const std::string& path, size_t size);

// The shared real scans, or "" (and the test should skip) when they are not there.
std::string data_path(const std::string& name);

// Runs fn, which must throw leapcast::InputError whose message is one line, contains every
// fragment (case-insensitive) and names `file` (its base name is enough).
void expect_input_error(const std::function<void()>& fn, const std::string& file,
                        const std::vector<std::string>& fragments);

}  // namespace leapcast::io::test

#define LEAPCAST_REQUIRE_DATA(var, name)                         \
  const std::string var = ::leapcast::io::test::data_path(name); \
  if (var.empty()) GTEST_SKIP() << "shared scan " << (name) << " is not present"
