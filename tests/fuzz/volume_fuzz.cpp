// libFuzzer target: bytes -> a temporary file with extension LEAPCAST_FUZZ_EXT -> io::read_volume.
// Every bad file must be an InputError; a crash, hang, leak or other exception is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "leapcast/io/volume_io.hpp"

// teem leaks its header parser's arrays on some error paths (inside nrrdLoad, after which
// nrrdNuke cannot reach them); found by this fuzzer, and not ours to fix, so only teem's own
// allocations are exempt from the leak check.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libteem.so\n";
}

namespace {
std::string temp_path() {
  static const std::string path =
      "/tmp/leapcast_fuzz_" + std::to_string(getpid()) + LEAPCAST_FUZZ_EXT;
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = temp_path();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    (void)leapcast::io::read_volume(path);
  } catch (const leapcast::InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}
