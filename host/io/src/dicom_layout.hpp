// A structural check of one DICOM file before GDCM parses it.
//
// GDCM (Debian's build keeps its assertions) aborts the whole process on many files that end
// mid-element, and it reads short pixel data without complaint, leaving the missing pixels
// undefined. So every file is first walked element by element, seeking over values: each
// element, sequence item and pixel fragment must lie inside the file, up to and including the
// pixel data. Only headers are read, so the walk costs a few hundred small reads per file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace leapcast::io::detail {

struct DicomLayout {
  // Where the PixelData (7FE0,0010) value starts and how long it is; absent in files that hold
  // no image (DICOMDIR, structured reports).
  bool has_pixel_data = false;
  uint64_t pixel_value_start = 0;
  uint32_t pixel_length = 0;  // 0xffffffff when encapsulated
  bool encapsulated = false;  // compressed fragments (undefined length)
  bool big_endian = false;    // the retired explicit big-endian transfer syntax
  bool part10 = false;        // has the 128-byte preamble, "DICM" and a meta header
  std::string transfer_syntax;
  // Uncompressed little-endian pixels that can be read straight from the file.
  bool native_pixels() const {
    return has_pixel_data && !encapsulated && !big_endian &&
           transfer_syntax != "1.2.840.10008.1.2.1.99";
  }
};

// Throws InputError naming file when it is truncated or structurally corrupt.
DicomLayout check_dicom_layout(const std::string& file);

}  // namespace leapcast::io::detail
