#include "test_support.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

namespace leapcast::io::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "leapcast-io-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

Volume random_volume(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin, uint32_t seed) {
  Volume v;
  v.dims = dims;
  v.spacing_mm = spacing;
  v.origin_mm = origin;
  v.hu.resize(v.voxel_count());
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> hu(-1024, 3071);
  for (auto& x : v.hu) x = static_cast<int16_t>(hu(rng));
  v.hu.front() = -32768;
  v.hu.back() = 32767;
  return v;
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

void truncate_file(const std::string& path, size_t size) {
  fs::resize_file(path, size);
}

std::string data_path(const std::string& name) {
  const std::string p = std::string(LEAPCAST_DATA_DIR) + "/" + name;
  std::error_code ec;
  return fs::exists(p, ec) ? p : std::string();
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

void expect_input_error(const std::function<void()>& fn, const std::string& file,
                        const std::vector<std::string>& fragments) {
  try {
    fn();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
    EXPECT_NE(msg.find(fs::path(file).filename().string()), std::string::npos)
        << "message does not name " << file << ": " << msg;
    for (const auto& f : fragments) {
      EXPECT_NE(lower(msg).find(lower(f)), std::string::npos)
          << "message lacks '" << f << "': " << msg;
    }
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-InputError: " << e.what();
    return;
  }
  ADD_FAILURE() << "no InputError thrown";
}

}  // namespace leapcast::io::test
