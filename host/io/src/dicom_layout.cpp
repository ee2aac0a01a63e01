#include "dicom_layout.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "io_util.hpp"

namespace leapcast::io::detail {

namespace {

constexpr uint32_t kUndefined = 0xffffffffu;
constexpr int kMaxDepth = 32;

struct Tag {
  uint16_t group;
  uint16_t element;
  bool operator==(const Tag&) const = default;
};
constexpr Tag kItem{0xfffe, 0xe000};
constexpr Tag kItemEnd{0xfffe, 0xe00d};
constexpr Tag kSequenceEnd{0xfffe, 0xe0dd};
constexpr Tag kPixelData{0x7fe0, 0x0010};
constexpr Tag kTransferSyntax{0x0002, 0x0010};

std::string tag_text(Tag t) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "(%04X,%04X)", t.group, t.element);
  return buf;
}

bool is_long_vr(const char vr[2]) {
  static const char* kLong[] = {"OB", "OW", "OF", "SQ", "UT", "UN", "OD",
                                "OL", "OV", "UC", "UR", "SV", "UV"};
  for (const char* l : kLong) {
    if (vr[0] == l[0] && vr[1] == l[1]) return true;
  }
  return false;
}

// Only the VRs of PS3.5: GDCM asserts (aborting the process) on any other pair of letters in the
// file meta group, found by fuzz_dicom with (0002,0003) "WI".
bool looks_like_vr(const unsigned char* b) {
  static const char* kVrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD",
                               "IS", "LO", "LT", "OB", "OD", "OF", "OL", "OV", "OW",
                               "PN", "SH", "SL", "SQ", "SS", "ST", "SV", "TM", "UC",
                               "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const char* vr : kVrs) {
    if (b[0] == static_cast<unsigned char>(vr[0]) && b[1] == static_cast<unsigned char>(vr[1])) {
      return true;
    }
  }
  return false;
}

class Walker {
 public:
  Walker(const std::string& file, uint64_t size)
      : file_(file), size_(size), in_(file, std::ios::binary) {
    if (!in_) fail(file, "cannot open the file");
  }

  DicomLayout run() {
    uint64_t pos = 0;
    unsigned char preamble[132] = {};
    if (size_ >= 132 && read_at(0, preamble, 132) && std::memcmp(preamble + 128, "DICM", 4) == 0) {
      part10_ = true;
      layout_.part10 = true;
      pos = walk_meta(132);
    } else if (unsigned char g[2] = {}; size_ >= 2 && read_at(0, g, 2) && u16(g, false) == 0x0002) {
      // No preamble, but a meta group: GDCM reads it as one (ReadCompat), so it is checked as
      // one (found by fuzz_dicom: 12 bytes, (0002,0000) as a sequence, an aborting assertion).
      pos = walk_meta(0);
    }
    if (layout_.transfer_syntax.empty()) {
      // No meta header: guess the data set's syntax from its first element, as GDCM's
      // FileMetaInformation::ReadCompat does. Its last rule reads a file whose first tag has a
      // group or element above 0xFF as big endian; missing that rule let files through that
      // GDCM then read byte-swapped, into a 3 GB allocation and an aborting assertion (found by
      // fuzz_dicom).
      unsigned char head[6] = {};
      need(pos, 6, Tag{0, 0});
      read_at(pos, head, 6);
      const uint16_t group = u16(head, false), element = u16(head + 2, false);
      explicit_vr_ = looks_like_vr(head + 4);
      if (group == 0x0800) {
        big_endian_ = true;  // ACR-NEMA, (0008,xxxx) byte-swapped
      } else if (group != 0x0008 && element != 0x0010 && explicit_vr_) {
        big_endian_ = group > 0xff || element > 0xff;
      }
      layout_.big_endian = big_endian_;
    } else if (layout_.transfer_syntax == "1.2.840.10008.1.2") {
      explicit_vr_ = false;
    } else if (layout_.transfer_syntax == "1.2.840.10008.1.2.2") {
      big_endian_ = true;
      layout_.big_endian = true;
    } else if (layout_.transfer_syntax == "1.2.840.10008.1.2.1.99") {
      // Deflated data set: its structure is inside a zlib stream that GDCM inflates; GDCM
      // reports a broken stream itself. Whether pixel data is there is left to it as well.
      layout_.has_pixel_data = true;
      return layout_;
    }
    if (pos >= size_) bad(true, "it ends before its data set");
    walk_dataset(pos, size_, explicit_vr_, 0, /*top=*/true);
    return layout_;
  }

 private:
  // Element headers are read through one cached block: a header of a few hundred elements then
  // costs one or two reads instead of a seek per element.
  bool read_at(uint64_t pos, unsigned char* dst, size_t n) {
    // An empty read must not reach memcpy with an empty block's null data() (found by
    // fuzz_dicom under UBSan).
    if (n == 0) return true;
    if (pos < block_start_ || pos + n > block_start_ + block_.size()) {
      block_start_ = pos;
      const uint64_t want = std::max<uint64_t>(n, kBlock);
      block_.resize(static_cast<size_t>(std::min<uint64_t>(want, size_ > pos ? size_ - pos : 0)));
      in_.clear();
      in_.seekg(static_cast<std::streamoff>(pos));
      if (!in_.read(reinterpret_cast<char*>(block_.data()),
                    static_cast<std::streamsize>(block_.size()))) {
        block_.clear();
        return false;
      }
      if (block_.size() < n) return false;
    }
    std::memcpy(dst, block_.data() + (pos - block_start_), n);
    return true;
  }

  // A file without the Part-10 preamble may be anything, so its problems are phrased as "not
  // DICOM"; a Part-10 file that breaks off is called truncated.
  [[noreturn]] void bad(bool truncation, const std::string& detail) {
    if (!part10_) fail(file_, "is not a readable DICOM file (" + detail + ")");
    fail(file_, (truncation ? "is truncated: " : "is corrupt: ") + detail);
  }

  void need(uint64_t pos, uint64_t n, Tag where) {
    if (pos + n > size_) {
      bad(true, "it ends inside element " + tag_text(where) + " at byte " + std::to_string(pos));
    }
  }

  uint16_t u16(const unsigned char* b, bool big) const {
    return big ? static_cast<uint16_t>(b[0] << 8 | b[1]) : static_cast<uint16_t>(b[1] << 8 | b[0]);
  }
  uint32_t u32(const unsigned char* b, bool big) const {
    return big ? (uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 | b[3])
               : (uint32_t{b[3]} << 24 | uint32_t{b[2]} << 16 | uint32_t{b[1]} << 8 | b[0]);
  }

  struct Element {
    Tag tag;
    uint32_t length;
    uint64_t value_start;
    bool sequence;  // SQ, or an undefined-length element that must be walked as one
    bool unknown;   // VR UN: an undefined-length UN holds implicit-VR items
  };

  Element read_element(uint64_t pos, bool explicit_vr, bool big) {
    unsigned char h[12] = {};
    need(pos, 8, Tag{0, 0});
    read_at(pos, h, 8);
    Element e{};
    e.tag = {u16(h, big), u16(h + 2, big)};
    if (e.tag.group == 0x0002 && !explicit_vr) {
      // The file meta group is explicit VR by PS3.10; GDCM asserts and aborts on an implicit one
      // (found by fuzz_dicom).
      bad(false, "file meta element " + tag_text(e.tag) + " at byte " + std::to_string(pos) +
                     " is not in explicit VR");
    }
    if (e.tag.group == 0xfffe || !explicit_vr) {
      e.length = u32(h + 4, big);
      e.value_start = pos + 8;
      e.sequence = e.length == kUndefined;
      return e;
    }
    const char vr[2] = {static_cast<char>(h[4]), static_cast<char>(h[5])};
    if (!looks_like_vr(h + 4)) {
      bad(false,
          "element " + tag_text(e.tag) + " at byte " + std::to_string(pos) + " has no valid VR");
    }
    if (is_long_vr(vr)) {
      need(pos, 12, e.tag);
      read_at(pos + 8, h + 8, 4);
      e.length = u32(h + 8, big);
      e.value_start = pos + 12;
    } else {
      e.length = u16(h + 6, big);
      e.value_start = pos + 8;
    }
    e.sequence = (vr[0] == 'S' && vr[1] == 'Q') || e.length == kUndefined;
    e.unknown = vr[0] == 'U' && vr[1] == 'N';
    return e;
  }

  uint64_t walk_meta(uint64_t pos) {
    for (;;) {
      // GDCM asserts when fewer than a whole element header follow the meta group.
      need(pos, 8, Tag{0x0002, 0});
      // One read of the element's tag and VR serves the checks below.
      unsigned char h[6] = {};
      read_at(pos, h, 6);
      if (u16(h, false) != 0x0002) return pos;
      if (!looks_like_vr(h + 4)) {
        bad(false, "file meta element " + tag_text(Tag{0x0002, u16(h + 2, false)}) + " at byte " +
                       std::to_string(pos) +
                       " has no valid VR (it is not in explicit VR, which the file meta group "
                       "must be)");
      }
      const Element e = read_element(pos, true, false);
      if (e.length == kUndefined) fail(file_, "has a corrupt file meta header (undefined length)");
      // PS3.10 Table 7.1-1 uses only these VRs in the file meta group; GDCM asserts and aborts
      // on others there, a sequence for one (found by fuzz_dicom).
      const std::string_view v(reinterpret_cast<const char*>(h + 4), 2);
      if (v != "UL" && v != "OB" && v != "UI" && v != "AE" && v != "SH" && v != "UR") {
        bad(false, "file meta element " + tag_text(e.tag) + " at byte " + std::to_string(pos) +
                       " has VR " + std::string(v) + ", which the file meta group does not use");
      }
      need(e.value_start, e.length, e.tag);
      if (e.tag == kTransferSyntax && e.length < 128) {
        std::vector<unsigned char> v(e.length);
        read_at(e.value_start, v.data(), v.size());
        layout_.transfer_syntax =
            std::string(trim(std::string_view(reinterpret_cast<const char*>(v.data()), v.size())));
      }
      pos = e.value_start + e.length;
    }
  }

  // Walks elements from pos until `end` (top level or a defined-length item) or an item
  // delimiter (undefined-length item); returns the position after what was walked.
  uint64_t walk_dataset(uint64_t pos, uint64_t end, bool explicit_vr, int depth, bool top) {
    if (depth > kMaxDepth) bad(false, "sequences nested too deeply");
    while (pos < end) {
      const Element e = read_element(pos, explicit_vr, big_endian_);
      if (e.tag == kItemEnd) {
        if (top) bad(false, "stray item delimiter at byte " + std::to_string(pos));
        return e.value_start;
      }
      if (e.tag.group == 0xfffe) {
        bad(false, "unexpected item tag at byte " + std::to_string(pos));
      }
      if (top && e.tag == kPixelData) {
        layout_.has_pixel_data = true;
        layout_.pixel_value_start = e.value_start;
        layout_.pixel_length = e.length;
        // A slice has pixels. (fuzz_dicom's first input with an empty one was really a
        // big-endian guess, see run(); the check stays, as nothing can be read from it.)
        if (e.length == 0) {
          fail(file_,
               "the pixel data element (7FE0,0010) at byte " + std::to_string(pos) + " is empty");
        }
        if (e.length == kUndefined) {
          layout_.encapsulated = true;
          walk_fragments(e.value_start);
        } else if (e.value_start + e.length > size_) {
          fail(file_, "the pixel data is truncated: " + std::to_string(size_ - e.value_start) +
                          " of " + std::to_string(e.length) + " bytes are present");
        }
        // GDCM's header pass stops here too.
        return size_;
      }
      if (e.sequence) {
        const bool inner_explicit = explicit_vr && !e.unknown;
        pos =
            e.length == kUndefined
                ? walk_sequence(e.value_start, kUndefined, inner_explicit, depth + 1)
                : walk_sequence(e.value_start, e.value_start + e.length, inner_explicit, depth + 1);
        continue;
      }
      need(e.value_start, e.length, e.tag);
      pos = e.value_start + e.length;
    }
    if (pos > end) bad(false, "an element overruns its item");
    return pos;
  }

  uint64_t walk_sequence(uint64_t pos, uint64_t end, bool explicit_vr, int depth) {
    if (depth > kMaxDepth) bad(false, "sequences nested too deeply");
    for (;;) {
      if (end != kUndefined && pos >= end) {
        if (pos > end) bad(false, "a sequence overruns its length");
        return pos;
      }
      const Element item = read_element(pos, false, big_endian_);
      if (item.tag == kSequenceEnd) return item.value_start;
      if (!(item.tag == kItem)) {
        bad(false, "expected a sequence item at byte " + std::to_string(pos));
      }
      if (item.length == kUndefined) {
        pos = walk_dataset(item.value_start, size_ + 1, explicit_vr, depth + 1, false);
      } else {
        need(item.value_start, item.length, item.tag);
        walk_dataset(item.value_start, item.value_start + item.length, explicit_vr, depth + 1,
                     false);
        pos = item.value_start + item.length;
      }
    }
  }

  void walk_fragments(uint64_t pos) {
    for (;;) {
      const Element item = read_element(pos, false, big_endian_);
      if (item.tag == kSequenceEnd) return;
      if (!(item.tag == kItem) || item.length == kUndefined) {
        bad(false, "bad pixel data fragment at byte " + std::to_string(pos));
      }
      if (item.value_start + item.length > size_) {
        fail(file_, "the compressed pixel data is truncated");
      }
      pos = item.value_start + item.length;
    }
  }

  std::string file_;
  uint64_t size_;
  std::ifstream in_;
  static constexpr uint64_t kBlock = 64 << 10;
  std::vector<unsigned char> block_;
  uint64_t block_start_ = 0;
  bool part10_ = false;
  bool explicit_vr_ = true;
  bool big_endian_ = false;
  DicomLayout layout_;
};

}  // namespace

DicomLayout check_dicom_layout(const std::string& file) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) fail(file, "cannot read the file: " + ec.message());
  if (size == 0) fail(file, "is empty");
  return Walker(file, size).run();
}

}  // namespace leapcast::io::detail
