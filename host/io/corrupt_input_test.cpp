// Damaged files of every format: each must give one InputError line naming the file and the
// problem, never a volume.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "leapcast/io/volume_io.hpp"
#include "test_support.hpp"

// teem leaks its gzip stream when a gzip NRRD breaks off (_nrrdGzOpen's buffers are never
// freed on that error path). Under LEAPCAST_SANITIZE, tell LeakSanitizer about that one leak;
// slow unwinding lets the stack reach teem through zlib, which has no frame pointers.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:_nrrdGzOpen\n";
}
extern "C" const char* __asan_default_options() {
  return "fast_unwind_on_malloc=0";
}

namespace leapcast::io {
namespace {

using test::expect_input_error;
using test::random_volume;
using test::TempDir;

Volume sample() {
  return random_volume({16, 12, 10}, {0.8, 0.8, 1.6}, {1, 2, 3}, 11);
}

size_t size_of(const std::string& path) {
  return std::filesystem::file_size(path);
}

TEST(CorruptNrrd, TruncatedAttachedRawData) {
  TempDir dir;
  const std::string path = dir.file("t.nrrd");
  write_nrrd(sample(), path);
  test::truncate_file(path, size_of(path) - 100);
  expect_input_error([&] { read_volume(path); }, path, {"truncated", "fread got only 1870"});
}

TEST(CorruptNrrd, TruncatedDetachedDataFile) {
  TempDir dir;
  const std::string path = dir.file("t.nhdr");
  write_nrrd(sample(), path);
  test::truncate_file(dir.file("t.raw"), 1000);
  expect_input_error([&] { read_volume(path); }, path, {"truncated", "only 500"});
}

TEST(CorruptNrrd, MissingDetachedDataFile) {
  TempDir dir;
  const std::string path = dir.file("t.nhdr");
  write_nrrd(sample(), path);
  std::filesystem::remove(dir.file("t.raw"));
  expect_input_error([&] { read_volume(path); }, path, {"t.raw"});
}

TEST(CorruptNrrd, TruncatedGzipData) {
  TempDir dir;
  const std::string path = dir.file("t.nrrd");
  write_nrrd(sample(), path, Compression::gzip);
  test::truncate_file(path, size_of(path) - 200);
  expect_input_error([&] { read_volume(path); }, path, {});
}

TEST(CorruptNrrd, GarbledHeader) {
  TempDir dir;
  const std::string path = dir.file("g.nrrd");
  write_nrrd(sample(), path);
  auto bytes = test::read_bytes(path);
  bytes[2] = 'X';  // NRRD0004 -> NRXD0004
  test::write_bytes(path, bytes);
  expect_input_error([&] { read_volume(path); }, path, {"NRRD"});
  test::write_text(path, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4\nencoding: raw\n\n");
  expect_input_error([&] { read_volume(path); }, path, {"sizes"});
}

TEST(CorruptNrrd, DistanceFieldWithoutItsKeysOrOfTheWrongType) {
  TempDir dir;
  const std::string path = dir.file("ds.nrrd");
  write_nrrd(sample(), path);
  expect_input_error([&] { read_distance_field(path); }, path, {"float"});
  std::string text =
      "NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 1\nendian: little\n"
      "encoding: raw\nleapcast_kind:=lumen\n\n";
  const float one = 1.0f;
  text.append(reinterpret_cast<const char*>(&one), sizeof one);
  test::write_text(path, text);
  expect_input_error([&] { read_distance_field(path); }, path, {"leapcast_lumen_max_hu"});
}

TEST(CorruptNifti, TruncatedData) {
  TempDir dir;
  const std::string path = dir.file("t.nii");
  write_nifti(sample(), path);
  test::truncate_file(path, size_of(path) - 64);
  expect_input_error([&] { read_volume(path); }, path, {"truncated"});
}

TEST(CorruptNifti, TruncatedGzip) {
  TempDir dir;
  const std::string path = dir.file("t.nii.gz");
  write_nifti(sample(), path);
  test::truncate_file(path, size_of(path) / 2);
  expect_input_error([&] { read_volume(path); }, path, {"truncated"});
}

TEST(CorruptNifti, HeaderPromisingMoreThanTheFileHoldsIsRefusedBeforeAllocating) {
  // Found by fuzz_nii: a small file whose header claims gigabytes made the reader allocate them.
  TempDir dir;
  const std::string path = dir.file("big.nii");
  write_nifti(sample(), path);
  auto bytes = test::read_bytes(path);
  for (int d = 1; d <= 3; ++d) {  // dim[1..3]: little-endian int16 at byte 40 + 2 d, now 1000
    bytes[size_t(40 + 2 * d)] = 0xe8;
    bytes[size_t(41 + 2 * d)] = 0x03;
  }
  test::write_bytes(path, bytes);
  expect_input_error([&] { read_volume(path); }, path, {"truncated", "more than the"});
}

TEST(CorruptNifti, GarbledHeader) {
  TempDir dir;
  const std::string path = dir.file("g.nii");
  write_nifti(sample(), path);
  auto bytes = test::read_bytes(path);
  for (size_t i = 0; i < 348; ++i) bytes[i] = static_cast<uint8_t>(0xA5 ^ i);
  test::write_bytes(path, bytes);
  expect_input_error([&] { read_volume(path); }, path, {"not a valid NIfTI-1"});
  test::write_text(path, "tiny");
  expect_input_error([&] { read_volume(path); }, path, {"not a valid NIfTI-1"});
}

TEST(CorruptMetaImage, DimSizeLargerThanTheData) {
  TempDir dir;
  const std::string path = dir.file("d.mhd");
  write_metaimage(sample(), path);
  std::string header(reinterpret_cast<const char*>(test::read_bytes(path).data()), size_of(path));
  header.replace(header.find("DimSize = 16 12 10"), 18, "DimSize = 16 12 11");
  test::write_text(path, header);
  expect_input_error([&] { read_volume(path); }, path, {"DimSize", "truncated"});
  header.replace(header.find("DimSize = 16 12 11"), 18, "DimSize = 16 12 9");
  test::write_text(path, header);
  expect_input_error([&] { read_volume(path); }, path, {"does not match"});
}

TEST(CorruptMetaImage, TruncatedLocalData) {
  TempDir dir;
  const std::string path = dir.file("t.mha");
  write_metaimage(sample(), path);
  test::truncate_file(path, size_of(path) - 2);
  expect_input_error([&] { read_volume(path); }, path, {"truncated"});
}

TEST(CorruptMetaImage, TruncatedCompressedData) {
  TempDir dir;
  const std::string path = dir.file("t.mha");
  write_metaimage(sample(), path, Compression::gzip);
  test::truncate_file(path, size_of(path) - 300);
  expect_input_error([&] { read_volume(path); }, path, {"truncated"});
}

TEST(CorruptMetaImage, CorruptCompressedData) {
  TempDir dir;
  const std::string path = dir.file("c.mhd");
  write_metaimage(sample(), path, Compression::gzip);
  auto bytes = test::read_bytes(dir.file("c.zraw"));
  for (size_t i = 2; i < bytes.size(); i += 3) bytes[i] ^= 0x5a;
  test::write_bytes(dir.file("c.zraw"), bytes);
  expect_input_error([&] { read_volume(path); }, path, {"compressed"});
}

TEST(CorruptMetaImage, GarbledOrUnsupportedHeaders) {
  TempDir dir;
  const std::string path = dir.file("h.mha");
  const auto check = [&](const std::string& text, const std::string& fragment) {
    test::write_text(path, text);
    expect_input_error([&] { read_volume(path); }, path, {fragment});
  };
  check(std::string("\x89PNG\r\n\x1a\n\0\0garbage", 17), "not a MetaImage header");
  check(std::string("NDims = 3\n\x01\x02\x03\n", 14), "binary");
  check("NDims = 3\nthis line has no equals sign\n", "line 2");
  check("NDims = 2\nDimSize = 4 4\nElementType = MET_SHORT\nElementDataFile = LOCAL\n", "NDims");
  check("NDims = 3\nDimSize = 4 4\nElementType = MET_SHORT\nElementDataFile = LOCAL\n", "DimSize");
  check("NDims = 3\nDimSize = 1 1 1\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n",
        "MET_LONG_LONG");
  check("NDims = 3\nDimSize = 1 1 1\nElementDataFile = LOCAL\n", "ElementType");
  check("NDims = 3\nDimSize = 1 1 2\nElementType = MET_SHORT\nElementDataFile = LIST\n", "LIST");
  check("NDims = 3\nDimSize = 1 1 2\nElementType = MET_SHORT\nElementDataFile = s%03d.raw 1 2 1\n",
        "pattern");
  check(
      "NDims = 3\nDimSize = 1 1 1\nElementNumberOfChannels = 3\nElementType = MET_UCHAR\n"
      "ElementDataFile = LOCAL\n",
      "ElementNumberOfChannels");
  check(
      "NDims = 3\nDimSize = 1 1 1\nElementSpacing = 1 0 1\nElementType = MET_UCHAR\n"
      "ElementDataFile = LOCAL\n",
      "ElementSpacing");
  check("NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\n", "ElementDataFile");
  check(
      "NDims = 3\nDimSize = 1 1 1\nTransformMatrix = 0.8 0.6 0 -0.6 0.8 0 0 0 1\n"
      "ElementType = MET_UCHAR\nElementDataFile = LOCAL\nx",
      "oblique");
  check("NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nElementDataFile = missing.raw\n",
        "missing.raw");
  check("", "empty");
}

}  // namespace
}  // namespace leapcast::io
