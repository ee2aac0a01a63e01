// DICOM series: the two real scans in shared/data, and small synthetic series written with GDCM
// that exercise ordering, rescale, reorientation and every refusal.
#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmFile.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "leapcast/io/volume_io.hpp"
#include "test_support.hpp"

namespace leapcast::io {
namespace {

using test::expect_input_error;
using test::TempDir;

TEST(ChestCtDicom, ReadsTheSeriesWithHuSpacingAndOrigin) {
  LEAPCAST_REQUIRE_DATA(folder, "chest_ct_dicom");
  const Volume v = read_volume(folder);
  EXPECT_EQ(v.dims, glm::ivec3(512, 512, 141));
  EXPECT_DOUBLE_EQ(v.spacing_mm.x, 0.9765625);
  EXPECT_DOUBLE_EQ(v.spacing_mm.y, 0.9765625);
  EXPECT_NEAR(v.spacing_mm.z, 2.0, 1e-9);
  // Slices run inferior to superior: the first is the file at z = -164.5 mm.
  EXPECT_EQ(v.origin_mm, glm::dvec3(-250.0, -164.0, -164.5));
  const auto [lo, hi] = std::minmax_element(v.hu.begin(), v.hu.end());
  EXPECT_EQ(*lo, -1024);
  EXPECT_GT(*hi, 2000);
  EXPECT_LT(*hi, 4000);
  EXPECT_LT(v.at(255, 217, 135), -900) << "trachea";
  // Down the middle column of a mid slice (anterior to posterior, as image rows run): outside
  // air, then the mediastinum, then air behind the patient.
  EXPECT_LT(v.at(255, 20, 70), -900);
  for (int y = 192; y <= 256; y += 16) EXPECT_GT(v.at(255, y, 70), -200) << "y " << y;
  EXPECT_LT(v.at(255, 500, 70), -500);
}

TEST(TiltedHeadDicom, IsRefusedNamingTheGantryTilt) {
  LEAPCAST_REQUIRE_DATA(folder, "tilted_head_dicom");
  expect_input_error([&] { read_volume(folder); }, folder,
                     {"gantry tilt", "+18.5", "non-uniform slice spacing"});
}

// --- Synthetic series -----------------------------------------------------------------------

struct SliceSpec {
  std::string name;
  std::array<double, 3> position{0, 0, 0};
  std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
  int rows = 3;
  int cols = 4;
  double slope = 1.0;
  double intercept = -1024.0;
  std::string series = "1.2.3.4.5";
  std::string tilt;                          // GantryDetectorTilt, empty for none
  int pixel_base = 0;                        // stored value of pixel (0,0); pixel p holds base + p
  std::array<double, 2> spacing{0.5, 0.75};  // DICOM order: between rows, between columns
  size_t pixels = 0;                         // pixels stored; 0 for rows x cols
};

template <uint16_t G, uint16_t E, typename V>
void put(gdcm::DataSet& ds, const V& value) {
  gdcm::Attribute<G, E> a;
  a.SetValue(value);
  ds.Replace(a.GetAsDataElement());
}

void write_slice(const std::string& folder, const SliceSpec& s) {
  gdcm::Trace::SetWarning(false);
  gdcm::Writer writer;
  gdcm::File& file = writer.GetFile();
  file.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet& ds = file.GetDataSet();
  put<0x0008, 0x0016>(ds, "1.2.840.10008.5.1.4.1.1.2");
  put<0x0008, 0x0018>(
      ds, ("1.2.3.4.5.6." + std::to_string(std::hash<std::string>{}(s.name) % 100000)).c_str());
  put<0x0008, 0x0060>(ds, "CT");
  put<0x0020, 0x000d>(ds, "1.2.3.4");
  put<0x0020, 0x000e>(ds, s.series.c_str());
  if (!s.tilt.empty()) put<0x0018, 0x1120>(ds, std::stod(s.tilt));
  {
    gdcm::Attribute<0x0020, 0x0032> ipp;
    for (int i = 0; i < 3; ++i) ipp.SetValue(s.position[i], i);
    ds.Replace(ipp.GetAsDataElement());
    gdcm::Attribute<0x0020, 0x0037> iop;
    for (int i = 0; i < 6; ++i) iop.SetValue(s.orientation[i], i);
    ds.Replace(iop.GetAsDataElement());
    gdcm::Attribute<0x0028, 0x0030> ps;
    ps.SetValue(s.spacing[0], 0);
    ps.SetValue(s.spacing[1], 1);
    ds.Replace(ps.GetAsDataElement());
  }
  put<0x0028, 0x0002>(ds, uint16_t{1});
  put<0x0028, 0x0004>(ds, "MONOCHROME2");
  put<0x0028, 0x0010>(ds, static_cast<uint16_t>(s.rows));
  put<0x0028, 0x0011>(ds, static_cast<uint16_t>(s.cols));
  put<0x0028, 0x0100>(ds, uint16_t{16});
  put<0x0028, 0x0101>(ds, uint16_t{16});
  put<0x0028, 0x0102>(ds, uint16_t{15});
  put<0x0028, 0x0103>(ds, uint16_t{0});
  put<0x0028, 0x1052>(ds, s.intercept);
  put<0x0028, 0x1053>(ds, s.slope);
  std::vector<uint16_t> pixels(s.pixels != 0 ? s.pixels : static_cast<size_t>(s.rows) * s.cols);
  for (size_t p = 0; p < pixels.size(); ++p) pixels[p] = static_cast<uint16_t>(s.pixel_base + p);
  gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
  pd.SetVR(gdcm::VR::OW);
  pd.SetByteValue(reinterpret_cast<const char*>(pixels.data()),
                  static_cast<uint32_t>(pixels.size() * 2));
  ds.Replace(pd);
  gdcm::FileMetaInformation& meta = file.GetHeader();
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.SetFileName((folder + "/" + s.name).c_str());
  ASSERT_TRUE(writer.Write()) << s.name;
}

// Four axial slices 2.5 mm apart, written in shuffled name order.
std::vector<SliceSpec> axial_stack() {
  std::vector<SliceSpec> s(4);
  const char* names[4] = {"c.dcm", "a.dcm", "d.dcm", "b.dcm"};
  for (int k = 0; k < 4; ++k) {
    s[k].name = names[k];
    s[k].position = {-10.0, 20.0, 100.0 - 2.5 * k};
    s[k].pixel_base = 1000 + 100 * k;
  }
  return s;
}

void write_all(const TempDir& dir, const std::vector<SliceSpec>& slices) {
  for (const auto& s : slices) write_slice(dir.path(), s);
}

TEST(SyntheticDicom, OrdersSlicesByPositionAndAppliesEachRescale) {
  TempDir dir;
  auto slices = axial_stack();
  slices[2].slope = 2.0;
  slices[2].intercept = -3000.0;
  write_all(dir, slices);
  test::write_text(dir.file("README.txt"), "not a slice");
  const Volume v = read_dicom_series(dir.path());
  EXPECT_EQ(v.dims, glm::ivec3(4, 3, 4));
  EXPECT_DOUBLE_EQ(v.spacing_mm.x, 0.75);  // between columns
  EXPECT_DOUBLE_EQ(v.spacing_mm.y, 0.5);   // between rows
  EXPECT_DOUBLE_EQ(v.spacing_mm.z, 2.5);
  EXPECT_EQ(v.origin_mm, glm::dvec3(-10.0, 20.0, 92.5));
  // z = 0 is the lowest slice (spec 3), z = 3 the highest (spec 0).
  for (int z = 0; z < 4; ++z) {
    const SliceSpec& s = slices[3 - z];
    for (int y = 0; y < 3; ++y) {
      for (int x = 0; x < 4; ++x) {
        const double stored = s.pixel_base + y * 4 + x;
        EXPECT_EQ(v.at(x, y, z), static_cast<int16_t>(stored * s.slope + s.intercept));
      }
    }
  }
}

TEST(SyntheticDicom, ReindexesCoronalSlicesIntoPatientAxes) {
  TempDir dir;
  auto slices = axial_stack();
  // Coronal: rows run along +x, columns along -z (head to foot); slices step along +y.
  for (int k = 0; k < 4; ++k) {
    slices[k].orientation = {1, 0, 0, 0, 0, -1};
    slices[k].position = {-10.0, 5.0 * k, 50.0};
  }
  write_all(dir, slices);
  const Volume v = read_dicom_series(dir.path());
  EXPECT_EQ(v.dims, glm::ivec3(4, 4, 3));
  EXPECT_EQ(v.spacing_mm, glm::dvec3(0.75, 5.0, 0.5));
  // The lowest z is image row 2: 50 - 2 * 0.5.
  EXPECT_EQ(v.origin_mm, glm::dvec3(-10.0, 0.0, 49.0));
  for (int k = 0; k < 4; ++k) {
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        EXPECT_EQ(v.at(col, k, 2 - row), slices[k].pixel_base + row * 4 + col - 1024);
      }
    }
  }
}

TEST(SyntheticDicom, RefusesNonUniformSpacing) {
  TempDir dir;
  auto slices = axial_stack();
  slices[3].position[2] -= 1.0;
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(),
                     {"non-uniform slice spacing", "b.dcm"});
}

TEST(SyntheticDicom, RefusesAMissingMiddleSlice) {
  TempDir dir;
  auto slices = axial_stack();
  slices.erase(slices.begin() + 1);
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(),
                     {"non-uniform slice spacing"});
}

TEST(SyntheticDicom, RefusesGeometricTiltWithoutTheTag) {
  TempDir dir;
  auto slices = axial_stack();
  for (int k = 0; k < 4; ++k) slices[k].position[1] += 0.8 * k;
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"gantry tilt"});
}

TEST(SyntheticDicom, RefusesTiltAnnouncedByTheTag) {
  TempDir dir;
  auto slices = axial_stack();
  for (auto& s : slices) s.tilt = "-12.0";
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"gantry tilt", "-12.0"});
}

TEST(SyntheticDicom, RefusesObliqueOrientation) {
  TempDir dir;
  auto slices = axial_stack();
  const double c = std::cos(0.3);
  const double s = std::sin(0.3);
  for (int k = 0; k < 4; ++k) {
    slices[k].orientation = {c, s, 0, -s, c, 0};
  }
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"oblique"});
}

TEST(SyntheticDicom, RefusesMixedSeries) {
  TempDir dir;
  auto slices = axial_stack();
  slices[1].series = "9.9.9";
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(),
                     {"2 DICOM series", "9.9.9"});
}

TEST(SyntheticDicom, RefusesMixedSliceSizes) {
  TempDir dir;
  auto slices = axial_stack();
  slices[2].rows = 5;
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"mixes slice sizes"});
}

TEST(SyntheticDicom, RefusesRepeatedPositions) {
  TempDir dir;
  auto slices = axial_stack();
  slices[1].position = slices[0].position;
  write_all(dir, slices);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"same position"});
}

TEST(SyntheticDicom, RefusesASingleSlice) {
  TempDir dir;
  write_slice(dir.path(), axial_stack()[0]);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"single slice"});
}

TEST(SyntheticDicom, RefusesATruncatedSlice) {
  TempDir dir;
  write_all(dir, axial_stack());
  const std::string victim = dir.file("b.dcm");
  test::truncate_file(victim, std::filesystem::file_size(victim) - 10);
  expect_input_error([&] { read_dicom_series(dir.path()); }, victim, {"truncated"});
}

TEST(SyntheticDicom, RefusesASliceCutInsideItsHeader) {
  TempDir dir;
  write_all(dir, axial_stack());
  const std::string victim = dir.file("d.dcm");
  test::truncate_file(victim, 300);
  expect_input_error([&] { read_dicom_series(dir.path()); }, victim, {"truncated"});
}

// Wherever a slice is cut, reading fails cleanly: no crash, no assertion inside GDCM, no volume.
TEST(SyntheticDicom, RefusesASliceCutAtAnyLength) {
  TempDir dir;
  auto slices = axial_stack();
  slices.resize(2);
  write_all(dir, slices);
  const std::string victim = dir.file("c.dcm");
  const auto whole = test::read_bytes(victim);
  for (size_t cut = 0; cut < whole.size(); ++cut) {
    SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(whole.size()));
    test::write_bytes(victim, std::vector<uint8_t>(whole.begin(), whole.begin() + cut));
    EXPECT_THROW(read_dicom_series(dir.path()), InputError);
  }
}

TEST(SyntheticDicom, RefusesAGarbledDcmFile) {
  TempDir dir;
  write_all(dir, axial_stack());
  std::vector<uint8_t> junk(4000);
  for (size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<uint8_t>(i * 7919 >> 3);
  test::write_bytes(dir.file("e.dcm"), junk);
  expect_input_error([&] { read_dicom_series(dir.path()); }, "e.dcm", {"not a readable DICOM"});
}

TEST(SyntheticDicom, RefusesAnElementWhoseVrIsNoRealVr) {
  // Found by fuzz_dicom: (0002,0003) with VR "WI" made GDCM assert and abort the process.
  const std::pair<std::vector<uint8_t>, const char*> cases[] = {
      {{0x02, 0x00, 0x03, 0x00, 'U', 'I'}, "WI"},  // MediaStorageSOPInstanceUID, file meta
      {{0x28, 0x00, 0x10, 0x00, 'U', 'S'}, "XS"},  // Rows, data set
  };
  for (const auto& [element, bad_vr] : cases) {
    SCOPED_TRACE(bad_vr);
    TempDir dir;
    write_all(dir, axial_stack());
    auto bytes = test::read_bytes(dir.file("a.dcm"));
    const auto at = std::search(bytes.begin(), bytes.end(), element.begin(), element.end());
    ASSERT_NE(at, bytes.end());
    at[4] = static_cast<uint8_t>(bad_vr[0]);
    at[5] = static_cast<uint8_t>(bad_vr[1]);
    test::write_bytes(dir.file("a.dcm"), bytes);
    expect_input_error([&] { read_dicom_series(dir.path()); }, "a.dcm", {"no valid VR"});
  }
}

TEST(SyntheticDicom, RefusesAnEmptyPixelDataElement) {
  // A slice with no pixels; it starts with (0008,0060), which GDCM reads as little endian.
  TempDir dir;
  write_all(dir, axial_stack());
  const std::vector<uint8_t> bytes = {0x08, 0x00, 0x60, 0x00, 'C',  'S',  0x02, 0x00,
                                      'C',  'T',  0xe0, 0x7f, 0x10, 0x00, 'O',  'W',
                                      0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  test::write_bytes(dir.file("p.dcm"), bytes);
  expect_input_error([&] { read_dicom_series(dir.path()); }, "p.dcm", {"pixel data", "empty"});
}

TEST(SyntheticDicom, ReadsAFileWithoutPreambleInTheByteOrderGdcmGuesses) {
  // Found by fuzz_dicom (three times: a 1.1 GB and a 3 GB allocation, an aborting assertion):
  // GDCM reads a file whose first tag has a group or element above 0xFF as big endian. This one
  // is well formed little endian, (0028,1053) first, and read big endian its first length
  // (0x0200) runs past the end, so the walk refuses it before GDCM reads it byte-swapped.
  TempDir dir;
  write_all(dir, axial_stack());
  const std::vector<uint8_t> bytes = {0x28, 0x00, 0x53, 0x10, 'D',  'S',  0x02, 0x00, '0',
                                      ' ',  0xe0, 0x7f, 0x10, 0x00, 'O',  'W',  0x00, 0x00,
                                      0x04, 0x00, 0x00, 0x00, 0xe8, 0x03, 0xe9, 0x03};
  test::write_bytes(dir.file("q.dcm"), bytes);
  expect_input_error([&] { read_dicom_series(dir.path()); }, "q.dcm", {"not a readable DICOM"});
}

TEST(SyntheticDicom, RefusesASequenceInTheFileMetaGroup) {
  // Found by fuzz_dicom: (0002,0013) with VR SQ made GDCM assert and abort in its meta reader.
  TempDir dir;
  write_all(dir, axial_stack());
  auto bytes = test::read_bytes(dir.file("a.dcm"));
  const std::vector<uint8_t> uid = {0x02, 0x00, 0x10, 0x00, 'U', 'I'};  // TransferSyntaxUID
  const auto at = std::search(bytes.begin(), bytes.end(), uid.begin(), uid.end());
  ASSERT_NE(at, bytes.end());
  at[4] = 'S';
  at[5] = 'Q';
  test::write_bytes(dir.file("a.dcm"), bytes);
  expect_input_error([&] { read_dicom_series(dir.path()); }, "a.dcm", {"file meta", "VR SQ"});
}

TEST(SyntheticDicom, RefusesASequenceInTheFileMetaGroupOfAFileWithoutPreamble) {
  // Found by fuzz_dicom: these 12 bytes, (0002,0000) as SQ with no preamble, made GDCM abort.
  TempDir dir;
  write_all(dir, axial_stack());
  test::write_bytes(dir.file("s.dcm"), {0x02, 0x00, 0x00, 0x00, 'S', 'Q', 0x0c, 0x00, 0, 0, 0, 0});
  expect_input_error([&] { read_dicom_series(dir.path()); }, "s.dcm", {"file meta", "VR SQ"});
}

TEST(SyntheticDicom, RefusesAnImplicitVrFileMetaGroup) {
  // Found by fuzz_dicom: these 8 bytes, (0002,0002) in implicit VR, made GDCM assert and abort.
  TempDir dir;
  write_all(dir, axial_stack());
  test::write_bytes(dir.file("x.dcm"), {0x02, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00});
  expect_input_error([&] { read_dicom_series(dir.path()); }, "x.dcm", {"not in explicit VR"});
}

TEST(SyntheticDicom, RefusesFoldersWithoutSlices) {
  TempDir dir;
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(), {"no DICOM files"});
  test::write_text(dir.file("LICENSE"), "text");
  expect_input_error([&] { read_volume(dir.path()); }, dir.path(), {"no DICOM files"});
  expect_input_error([&] { read_dicom_series(dir.file("nope")); }, "nope", {"no such folder"});
}

// 65535 x 65535 slices would need 8 GiB each: refused by the memory check before anything is
// allocated (it used to end in std::bad_alloc), whatever the pixel data holds.
TEST(SyntheticDicom, RefusesSlicesTooLargeForMemoryBeforeAllocating) {
  // Whole slices, so that the pixel-data length check passes and the memory check decides (a
  // 65535^2 header over a few bytes is refused earlier, by that length check).
  TempDir dir;
  auto slices = axial_stack();
  for (auto& s : slices) s.rows = s.cols = 512;
  write_all(dir, slices);
  ::setenv("LEAPCAST_MEMORY_LIMIT", "1M", 1);
  expect_input_error([&] { read_dicom_series(dir.path()); }, dir.path(),
                     {"512x512x4 volume needs", "this process can use"});
  ::unsetenv("LEAPCAST_MEMORY_LIMIT");
}

}  // namespace
}  // namespace leapcast::io
