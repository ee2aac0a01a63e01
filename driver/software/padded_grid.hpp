// The volume and the distance field as the ray loop reads them: zero-padded 16-bit grids.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "leapcast/content_hash.hpp"
#include "leapcast/fields.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::software {

// Allocates big grids on 2 MiB boundaries and asks the kernel for transparent huge pages: rays
// step through z slices tens of kB apart, and with 4 kB pages nearly every sample needs a new TLB
// entry. Every allocation is zero already (big ones are fresh pages from mmap, small ones are
// cleared), so a grid's elements are default-initialised, not value-initialised: writing the
// zeros again would cost a pass over the grid on top of the kernel's own page clearing, and a
// grid that is mostly zero (padding, Ds outside the lumen) then touches only the pages it writes.
// So a GridVector<T>(n) or a first resize(n) holds zeros, but one that shrinks and then grows
// again keeps whatever its reused elements held: callers that reuse a grid overwrite it.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(size_t n);
  void deallocate(T* p, size_t n);
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};
// `bytes` of zeros; huge pages are asked for when `huge`, else the pages stay 4 kB so that a
// sparse grid only costs the pages it writes.
void* huge_page_allocate(size_t bytes, bool huge = true);
void huge_page_deallocate(void* p, size_t bytes);
template <class T>
T* HugePageAllocator<T>::allocate(size_t n) {
  return static_cast<T*>(huge_page_allocate(n * sizeof(T)));
}
template <class T>
void HugePageAllocator<T>::deallocate(T* p, size_t n) {
  huge_page_deallocate(p, n * sizeof(T));
}
template <class T>
using GridVector = std::vector<T, HugePageAllocator<T>>;

// Every sample the loop can touch lies within kPad voxels of the volume: the support box reaches
// one voxel out, a central difference one more, and float rounding of positions a hair beyond.
// With that many voxels of zeros on each side the 8-corner fetch needs no bounds checks, and the
// zeros are exactly "outside the volume reads 0" (air) and "Ds = 0 outside the volume".
inline constexpr int kPad = 3;

// Where a padded grid stores the cell whose lowest corner is padded voxel (px, py, pz), as plain
// integer arithmetic that the scalar and the SIMD walks both spell out. The grid is cut into
// bricks of 2^shift cells per edge, stored one after another (x fastest, then y, then z); inside a
// brick, voxels run x fastest with strides sy and sz. A brick also stores the voxel layer just past
// its last cell on each high side (the apron), so all 8 corners of any of its cells sit at the
// fixed offsets {0, 1, sy, sy + 1, sz, ...} from the lowest one, as in a plain row-major grid.
// Row-major order is the same formula with one brick holding the whole grid: a shift of 30
// sends every coordinate to brick 0.
struct GridAddress {
  int32_t shift = 30;
  int32_t mask = (1 << 30) - 1;
  int32_t sy = 0, sz = 0;                               // corner strides within a brick
  int32_t bricks_x = 1, bricks_xy = 1, brick_size = 0;  // brick counts; voxels per brick

  ptrdiff_t at(int px, int py, int pz) const {
    const ptrdiff_t brick =
        (ptrdiff_t(pz >> shift) * bricks_xy + ptrdiff_t(py >> shift) * bricks_x + (px >> shift));
    return brick * brick_size + ptrdiff_t(pz & mask) * sz + ptrdiff_t(py & mask) * sy + (px & mask);
  }
};

// How the padded grids of a volume are ordered in memory: "rows" (x fastest over the whole grid)
// or "bricks" of 2^brick_log2 cells per edge, see GridAddress.
enum class GridOrder { kRows, kBricks };
inline constexpr int kDefaultBrickLog2 = 3;
inline constexpr int kMinBrickLog2 = 1, kMaxBrickLog2 = 5;  // 2 to 32 cells per edge
// The brick edges there are, for messages: "2, 4, 8, 16 or 32".
std::string brick_sizes();

// The geometry shared by all padded grids of one volume. Padded voxel (0, 0, 0) is volume voxel
// (-kPad, -kPad, -kPad).
struct PaddedLayout {
  glm::ivec3 dims{0, 0, 0};  // of the data, without padding
  glm::ivec3 padded{0, 0, 0};
  GridOrder order = GridOrder::kRows;
  int brick_log2 = 0;          // bricks only
  glm::ivec3 bricks{1, 1, 1};  // bricks per axis
  GridAddress address;

  PaddedLayout() : PaddedLayout(glm::ivec3(0)) {}
  explicit PaddedLayout(glm::ivec3 data_dims, GridOrder order = GridOrder::kRows,
                        int brick_log2 = kDefaultBrickLog2);
  // Elements to allocate: every padded voxel, in bricks the aprons past the grid too, and 8 more
  // so that a 64-bit read at any element's offset stays inside the allocation.
  size_t size() const { return count_ + 8; }
  // Storage index of padded voxel (px, py, pz), each in [0, padded).
  ptrdiff_t at(int px, int py, int pz) const { return address.at(px, py, pz); }
  // Storage index of volume voxel (x, y, z), each in [-kPad, dims + kPad).
  ptrdiff_t index(int x, int y, int z) const { return at(x + kPad, y + kPad, z + kPad); }

 private:
  size_t count_ = 0;
};

// `rows` (a grid in `PaddedLayout(layout.dims)` order) in `layout`'s order; voxels of an apron
// past the padded grid are T{}.
template <class T>
GridVector<T> reorder(const GridVector<T>& rows, const PaddedLayout& layout);

// One voxel as a shaded sample reads it: its 12-bit value and its central differences
// v(x + e_a) - v(x - e_a) along each axis. The trilinear interpolation of the differences is
// exactly s(p + e_a) - s(p - e_a), so one 8-corner fetch gives the value and the central gradient.
struct alignas(8) VoxelRecord {
  int16_t v, dx, dy, dz;
};

// A padded grid kept in a file of the prep cache and mapped read-only: a page the frame never
// touches is never read into the process, so a one-shot render holds only the pages near the
// walls it sees, and nothing is built. The file is a 4096-byte header (magic, version, what the
// grid is and what it was built from, the data's checksum) followed by the grid exactly as in
// memory; docs/preprocessing.md has the layout.
// A hash of the sources that build and lay out a grid of this kind (GridFileKey::Kind), made
// at build time (grid_code.cmake): a file that other code built is stale even when its source
// volume or field is the same, so a change to what a grid holds cannot be mapped by mistake.
uint64_t grid_code(uint32_t kind);
struct GridFileKey {
  enum Kind : uint32_t {
    kRecords = 1,
    kCellMax = 2,
    kDsUnits = 3,
    kCellDistance = 4,
    kFieldCheck = 5
  };
  Kind kind = kRecords;
  glm::ivec3 dims{0, 0, 0};  // of the data, without padding
  GridOrder order = GridOrder::kRows;
  int brick_log2 = 0;
  uint32_t elem_size = 0;
  uint64_t count = 0;    // elements, PaddedLayout::size()
  uint64_t source = 0;   // content_hash() of what the grid was built from (volume or Ds)
  double unit_mm = 0.0;  // Ds units only
  uint32_t flags = 0;    // cell distance: its transparent prefix + 1, bit 31 when exact
  uint64_t code = 0;     // grid_code(kind) of the build that wrote it
  // A row-order grid of `count` elements of `elem_size` bytes over `dims`, built from `source`
  // by this build's code.
  static GridFileKey rows(Kind kind, glm::ivec3 dims, uint32_t elem_size, uint64_t count,
                          uint64_t source) {
    GridFileKey k;
    k.kind = kind;
    k.dims = dims;
    k.elem_size = elem_size;
    k.count = count;
    k.source = source;
    k.code = grid_code(kind);
    return k;
  }
  // The grid cache's files (docs/preprocessing.md), so the renderer that maps them and prep that
  // writes them agree on every key.
  static GridFileKey records(glm::ivec3 dims, uint64_t volume_source);
  static GridFileKey cell_max(glm::ivec3 dims, uint64_t volume_source);
  static GridFileKey ds_units(glm::ivec3 dims, uint64_t field_source, double unit_mm);
  static GridFileKey cell_distance(glm::ivec3 dims, uint64_t volume_source, int transparent_max,
                                   bool exact);
  static GridFileKey field_check(glm::ivec3 dims, uint64_t field_source, uint64_t volume_source);
};
// The grid cache's file names under a prep-cache stem.
struct GridFileNames {
  static std::string records(const std::string& stem) { return stem + ".records.grid"; }
  static std::string cell_max(const std::string& stem) { return stem + ".cellmax.grid"; }
  static std::string ds_units(const std::string& stem) { return stem + ".dsunits.grid"; }
  static std::string field_check(const std::string& stem) { return stem + ".fieldcheck.grid"; }
  static std::string cell_distance(const std::string& stem, int transparent_max, bool exact) {
    return stem + ".celldist-" + (exact ? "exact-" : "bricks-") + std::to_string(transparent_max) +
           ".grid";
  }
};
// A grid cache keeps a cell-distance file per transparent prefix it has seen; these bound them.
// mark_grid_file_used() sets a file's access time to now (not its modification time, which says
// when it was written), and evict_cell_distance_files() removes all but the `keep` most recently
// used cell-distance files under `stem` (of either method), returning how many it removed. A
// file removed while another process has it mapped stays valid there.
inline constexpr size_t kCellDistanceFilesKept = 8;
void mark_grid_file_used(const std::string& path);
size_t evict_cell_distance_files(const std::string& stem, size_t keep = kCellDistanceFilesKept);
// check_distance_field()'s passing verdict as the field-check file holds it.
struct KeptFieldCheck {
  uint64_t lumen_voxels, beyond_margin;
  double margin_mm;
  float max_ds_mm;
  uint32_t ok;
};
// A mapping of a grid file. While it lives, its address range is in a registry that the process's
// SIGBUS handler reads: a file truncated or rewritten in place under the mapping (by another
// program; the cache itself only ever renames new files in) makes the next touch of a lost page
// fault, and the handler then prints "leapcast: error: <path>: ..." and exits with status 2
// instead of dying of the signal, after removing the temporaries of live GridFileWriters. A
// SIGBUS at any other address goes on to the handler there was before, or kills as before.
class MappedGrid {
 public:
  MappedGrid(const void* base, size_t map_bytes, const std::string& path = std::string());
  MappedGrid(const MappedGrid&) = delete;
  MappedGrid& operator=(const MappedGrid&) = delete;
  ~MappedGrid();
  template <class T>
  const T* data() const {
    return reinterpret_cast<const T*>(static_cast<const char*>(base_) + kGridFileHeader);
  }
  static constexpr size_t kGridFileHeader = 4096;

 private:
  const void* base_;
  size_t map_bytes_;
  int slot_ = -1;  // in the SIGBUS registry, or -1 when it was full
};
// The files' checksum and the grids' source keys (leapcast/content_hash.hpp).
using leapcast::content_hash;
// DistanceField::content_key, or when it is 0 the XXH3-64 of ds_mm's bytes (the same value).
uint64_t field_key(const DistanceField& field);
// Maps `path` if its header is `key`'s and its data's checksum is right. Otherwise null, with
// *why saying what was wrong (empty when there is no file). The checksum is computed from chunks
// read with pread into a small buffer, so verifying does not make the mapping resident.
// verify_checksum false skips that pass (the header and size are still checked): for a file this
// process has just written with GridFileWriter, whose data it hashed on the way out.
std::shared_ptr<const MappedGrid> map_grid_file(const std::string& path, const GridFileKey& key,
                                                std::string* why, bool verify_checksum = true);
// Writes the grid under a temporary name beside `path` and renames it there, so a reader never
// sees a half-written file. Throws std::runtime_error naming the path on failure.
void write_grid_file(const std::string& path, const GridFileKey& key, const void* data);
// The same, with the data given in pieces, in order (a grid built a few slices at a time): the
// checksum is taken as the pieces pass. commit() renames the file into place once all of
// key.count elements came; a writer destroyed before that removes its temporary.
class GridFileWriter {
 public:
  GridFileWriter(const std::string& path, const GridFileKey& key);
  GridFileWriter(const GridFileWriter&) = delete;
  GridFileWriter& operator=(const GridFileWriter&) = delete;
  ~GridFileWriter();
  void append(const void* data, size_t bytes);
  void commit();

 private:
  void fail(const std::string& what);
  std::string path_, tmp_;
  GridFileKey key_;
  int fd_ = -1;
  size_t total_ = 0, written_ = 0;
  std::vector<uint64_t> parts_;  // the checksum's chunk hashes so far
  void* state_ = nullptr;        // XXH3 state of the chunk being filled
  int slot_ = -1;                // the temporary in leapcast/temp_files.hpp's registry
};

struct PaddedVolume {
  PaddedLayout layout;
  GridVector<VoxelRecord> records;
  // cell_max[index(x, y, z)]: the largest value of the 8 corners of the cell whose lowest corner
  // is voxel (x, y, z). One load decides that a sample is exactly transparent.
  GridVector<uint16_t> cell_max;
  // cell_max in row order, kept for cell_distance() when the layout is bricks (whose sweeps run
  // along rows); empty in row order, where cell_max is it.
  GridVector<uint16_t> cell_max_rows;
  // When set, the records or cell_max are these mappings (row order) and the vectors are empty.
  std::shared_ptr<const MappedGrid> mapped_records, mapped_cell_max;
  const VoxelRecord* record_data() const {
    return mapped_records ? mapped_records->data<VoxelRecord>() : records.data();
  }
  const uint16_t* cell_max_data() const {
    return mapped_cell_max ? mapped_cell_max->data<uint16_t>() : cell_max.data();
  }
  // cell_max in row order, whichever grid holds it.
  const uint16_t* cell_max_row_data() const {
    return layout.order == GridOrder::kRows ? cell_max_data() : cell_max_rows.data();
  }
};

// The volume in the 12-bit renderer format (HU + 1024, clamped to 0..4095), in the given order.
// sobel: the records' difference lanes hold 8 times the 3x3x3 Sobel difference (the central
// difference smoothed by [1 2 1] / 4 along the other two axes, rounded to the nearest integer;
// 8 x 4095 still fits int16) instead of the plain central difference. The value lane and
// cell_max are the same either way, so every transparency decision (and so every leap) is too.
PaddedVolume pad_volume(const Volume& volume, GridOrder order = GridOrder::kRows,
                        int brick_log2 = kDefaultBrickLog2, bool sobel = false);
// The scale of the difference lanes relative to the central difference v(x + 1) - v(x - 1).
inline constexpr int kSobelLaneScale = 8;

// The chessboard (L-infinity) distance, in cells, from each cell to the nearest cell that is not
// in the TF's transparent prefix (cell_max > transparent_max), saturated at kCellDistanceCap;
// cells beyond the grid count as transparent. Same layout (order) as cell_max. A sample whose cell
// has distance c >= 1 can skip every later sample of its ray that stays within c - 1 cells along
// each axis: those all fall in transparent cells, so the skip is exact for every TF with this
// transparent prefix, with a margin of one cell instead of 1.5 |h| of Ds.
inline constexpr int kCellDistanceCap = 64;
GridVector<uint8_t> cell_distance(const PaddedVolume& volume, int transparent_max);

// The per-volume summary behind cell_distance_bricks(): the least and the largest cell_max over
// each brick of 4x4x4 cells of the padded row grid (bricks past the grid's end hold fewer cells).
// Built once per volume; a TF edit then needs only this small grid, not the cells.
inline constexpr int kCellBrickLog2 = 2;
struct CellBricks {
  glm::ivec3 dims{0, 0, 0};      // bricks per axis
  std::vector<uint16_t> lo, hi;  // per brick, x fastest
};
CellBricks cell_bricks(const PaddedVolume& volume);

// A lower bound of cell_distance(volume, transparent_max), cell for cell, in the same layout,
// written into *out (resized; an existing allocation is reused): 0 exactly where the cell is not
// transparent, and at least 1 where it is. A brick whose cells are all transparent gets the
// chessboard distance, in bricks, to the nearest brick that is not, turned into cells; a brick
// with both kinds of cells gets 1 on its transparent cells. Any lower bound keeps the leap exact
// (docs/rendering-model.md), and this one costs a pass over the bricks plus one write of the cells.
void cell_distance_bricks(const PaddedVolume& volume, const CellBricks& bricks, int transparent_max,
                          GridVector<uint8_t>* out);

// Ds quantised to units of `unit_mm`, rounded down and saturated at 65535 units, so the decoded
// distance never exceeds the true one: a leap planned from it is at most as long as from Ds.
struct PaddedDistance {
  PaddedLayout layout;
  GridVector<uint16_t> units;
  std::shared_ptr<const MappedGrid> mapped;  // when set, the units (row order); `units` is empty
  const uint16_t* units_data() const { return mapped ? mapped->data<uint16_t>() : units.data(); }
  double unit_mm = 0.0;
  double max_mm = 0.0;  // the largest decoded distance
};
PaddedDistance pad_distance(const DistanceField& field, double unit_mm,
                            GridOrder order = GridOrder::kRows, int brick_log2 = kDefaultBrickLog2);

// The grid cache's records and cell_max files of `volume` (row order, central differences) and
// its Ds units file, written a few slices at a time: byte for byte what write_grid_file() of
// pad_volume()'s and pad_distance()'s grids writes, without holding either grid. `source` is
// content_hash() of the volume's values.
void write_volume_grid_files(const std::string& records_path, const std::string& cell_max_path,
                             const Volume& volume, uint64_t source);
void write_ds_units_grid_file(const std::string& path, const DistanceField& field, double unit_mm);

}  // namespace leapcast::software
