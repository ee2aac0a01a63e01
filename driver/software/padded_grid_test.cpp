#include "padded_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

namespace leapcast::software {
namespace {

// The grids skip value-initialisation (padded_grid.hpp): a new one must still read zero, small
// (calloc) or large (fresh mmap pages), also where freed memory was dirty before.
TEST(PaddedGrid, NewGridsAreZero) {
  for (const size_t n : {size_t(100), size_t(3) << 20}) {
    {
      GridVector<uint16_t> dirty(n);
      std::fill(dirty.begin(), dirty.end(), uint16_t(0xBEEF));
    }
    GridVector<uint16_t> fresh(n);
    EXPECT_EQ(std::count(fresh.begin(), fresh.end(), uint16_t(0)), ptrdiff_t(n)) << n;
    EXPECT_EQ(reinterpret_cast<uintptr_t>(fresh.data()) % alignof(VoxelRecord), 0u);
    GridVector<VoxelRecord> records;
    records.resize(n);
    EXPECT_TRUE(std::all_of(records.begin(), records.end(), [](const VoxelRecord& r) {
      return r.v == 0 && r.dx == 0 && r.dy == 0 && r.dz == 0;
    })) << n;
  }
}

TEST(PaddedGrid, VolumeIsConvertedAndSurroundedByZeros) {
  Volume v;
  v.dims = {3, 2, 2};
  v.hu = {-2000, -1024, 0, 100, 3071, 5000, -1, 1, 2, 3, 4, 5};
  const PaddedVolume g = pad_volume(v);
  const PaddedLayout& L = g.layout;
  EXPECT_EQ(L.padded, glm::ivec3(3 + 2 * kPad, 2 + 2 * kPad, 2 + 2 * kPad));
  const auto value = [&](int x, int y, int z) -> int {
    return v.contains(x, y, z) ? voxel12(v.at(x, y, z)) : 0;
  };
  for (int z = -kPad + 1; z < 2 + kPad - 1; ++z) {
    for (int y = -kPad + 1; y < 2 + kPad - 1; ++y) {
      for (int x = -kPad + 1; x < 3 + kPad - 1; ++x) {
        const VoxelRecord& r = g.records[L.index(x, y, z)];
        EXPECT_EQ(r.v, value(x, y, z)) << x << "," << y << "," << z;
        EXPECT_EQ(r.dx, value(x + 1, y, z) - value(x - 1, y, z));
        EXPECT_EQ(r.dy, value(x, y + 1, z) - value(x, y - 1, z));
        EXPECT_EQ(r.dz, value(x, y, z + 1) - value(x, y, z - 1));
        int m = 0;
        for (int k = 0; k < 8; ++k)
          m = std::max(m, value(x + (k & 1), y + (k >> 1 & 1), z + (k >> 2)));
        EXPECT_EQ(g.cell_max[L.index(x, y, z)], m);
      }
    }
  }
  EXPECT_EQ(g.records[L.index(0, 0, 0)].v, 0);
  EXPECT_EQ(g.records[L.index(2, 1, 0)].v, 4095);
}

TEST(PaddedGrid, CellDistanceIsTheChessboardDistanceToTheNearestVisibleCell) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    Volume v;
    v.dims = {9 + 20 * trial, 7, 6 + 2 * trial};
    v.hu.resize(size_t(v.dims.x) * v.dims.y * v.dims.z);
    // Sparse dense voxels in air, so that distances of several cells occur.
    for (auto& h : v.hu) h = int16_t(rng() % 40 == 0 ? 200 : -1000);
    const PaddedVolume g = pad_volume(v);
    const int transparent_max = voxel12(-500);
    const GridVector<uint8_t> cd = cell_distance(g, transparent_max);
    const PaddedLayout& L = g.layout;
    const glm::ivec3 n = L.padded;
    const auto at = [&](int x, int y, int z) { return size_t(L.at(x, y, z)); };
    for (int z = 0; z < n.z; ++z) {
      for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
          int want = kCellDistanceCap;
          for (int c = 0; c < n.z; ++c) {
            for (int b = 0; b < n.y; ++b) {
              for (int a = 0; a < n.x; ++a) {
                if (g.cell_max[at(a, b, c)] <= transparent_max) continue;
                want =
                    std::min(want, std::max({std::abs(a - x), std::abs(b - y), std::abs(c - z)}));
              }
            }
          }
          ASSERT_EQ(int(cd[at(x, y, z)]), want) << x << "," << y << "," << z;
        }
      }
    }
  }
}

// The brick bound must never exceed the exact distance (that would skip a visible sample), must
// agree with it on which cells are transparent, and should reach the cap deep in empty space.
TEST(PaddedGrid, BrickCellDistanceIsALowerBoundThatKeepsTransparency) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    Volume v;
    v.dims = {70 + 13 * trial, 9 + 7 * trial, 5 + 11 * trial};
    v.hu.resize(size_t(v.dims.x) * v.dims.y * v.dims.z);
    // Clustered tissue in air, graded values so that thresholds cut bricks into mixed ones.
    const int period = 1 + trial * 40;
    for (auto& h : v.hu) h = int16_t(rng() % period == 0 ? int(rng() % 1200) - 600 : -1000);
    for (GridOrder order : {GridOrder::kRows, GridOrder::kBricks}) {
      const PaddedVolume g = pad_volume(v, order);
      const CellBricks bricks = cell_bricks(g);
      GridVector<uint8_t> bound;  // reused across thresholds, as the renderer does
      size_t capped = 0;
      for (int hu : {-1025, -1000, -700, -200, 0, 300, 3000}) {
        const int t = hu < -1024 ? -1 : voxel12(int16_t(hu));
        const GridVector<uint8_t> exact = cell_distance(g, t);
        cell_distance_bricks(g, bricks, t, &bound);
        ASSERT_EQ(bound.size(), exact.size());
        const glm::ivec3 n = g.layout.padded;
        for (int z = 0; z < n.z; ++z) {
          for (int y = 0; y < n.y; ++y) {
            for (int x = 0; x < n.x; ++x) {
              const size_t i = size_t(g.layout.at(x, y, z));
              ASSERT_LE(bound[i], exact[i]) << x << "," << y << "," << z << " t " << t;
              ASSERT_EQ(bound[i] == 0, exact[i] == 0) << x << "," << y << "," << z << " t " << t;
              capped += bound[i] == kCellDistanceCap;
            }
          }
        }
      }
      EXPECT_GT(capped, 0u);  // the all-transparent threshold saturates everywhere
    }
  }
}

TEST(PaddedGrid, BrickCellDistanceRefusesAnotherVolumesSummary) {
  Volume a, b;
  a.dims = {8, 8, 8};
  a.hu.assign(512, -1000);
  b.dims = {16, 8, 8};
  b.hu.assign(1024, -1000);
  const PaddedVolume pa = pad_volume(a), pb = pad_volume(b);
  GridVector<uint8_t> out;
  EXPECT_THROW(cell_distance_bricks(pb, cell_bricks(pa), 100, &out), std::invalid_argument);
}

TEST(PaddedGrid, DistanceRoundsDownAndSaturates) {
  DistanceField f;
  f.dims = {4, 1, 1};
  f.spacing_mm = {0.5, 0.7, 1.0};
  f.ds_mm = {0.0, 1.2345f, 1e9f, std::nanf("")};
  const PaddedDistance d = pad_distance(f, 0.25 / 128);
  const auto decoded = [&](int x) { return d.units[d.layout.index(x, 0, 0)] * d.unit_mm; };
  EXPECT_EQ(decoded(0), 0.0);
  EXPECT_LE(decoded(1), 1.2345f);
  EXPECT_GT(decoded(1), 1.2345f - d.unit_mm);
  EXPECT_EQ(decoded(2), d.max_mm);
  EXPECT_EQ(decoded(3), 0.0);
  EXPECT_EQ(d.units[d.layout.index(-1, 0, 0)], 0);
  EXPECT_EQ(d.units[d.layout.index(4, 0, 0)], 0);
}

// Every brick size must store each padded voxel where GridAddress says, with a cell's 8 corners at
// the fixed offsets from its lowest one, and give the cell distance and Ds of the row order.
TEST(PaddedGrid, BricksHoldTheRowOrderGridsAtEveryCorner) {
  std::mt19937 rng(3);
  Volume v;
  v.dims = {13, 9, 11};  // padded 19 x 15 x 17: no brick size divides it
  v.hu.resize(size_t(v.dims.x) * v.dims.y * v.dims.z);
  for (auto& h : v.hu) h = int16_t(rng() % 30 == 0 ? 300 : -1000 + int(rng() % 200));
  DistanceField f;
  f.dims = v.dims;
  f.ds_mm.resize(v.hu.size());
  for (auto& d : f.ds_mm) d = float(rng() % 1000) * 0.01f;
  const PaddedVolume rows = pad_volume(v);
  const int transparent_max = voxel12(-500);
  const GridVector<uint8_t> rows_cd = cell_distance(rows, transparent_max);
  const PaddedDistance rows_ds = pad_distance(f, 0.01);
  for (int log2 = kMinBrickLog2; log2 <= kMaxBrickLog2; ++log2) {
    SCOPED_TRACE("brick " + std::to_string(1 << log2));
    const PaddedVolume b = pad_volume(v, GridOrder::kBricks, log2);
    const PaddedDistance ds = pad_distance(f, 0.01, GridOrder::kBricks, log2);
    const GridVector<uint8_t> cd = cell_distance(b, transparent_max);
    const PaddedLayout& L = b.layout;
    ASSERT_EQ(L.order, GridOrder::kBricks);
    const GridAddress& A = L.address;
    const ptrdiff_t corner[8] = {0,    1,        A.sy,        A.sy + 1,
                                 A.sz, A.sz + 1, A.sz + A.sy, A.sz + A.sy + 1};
    const glm::ivec3 n = L.padded;
    const auto value = [&](const auto& grid, const PaddedLayout& G, int x, int y, int z) {
      using T = std::decay_t<decltype(grid[0])>;
      return x < n.x && y < n.y && z < n.z ? grid[size_t(G.at(x, y, z))] : T{};
    };
    for (int z = 0; z < n.z; ++z) {
      for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
          const size_t i = size_t(L.at(x, y, z));
          ASSERT_LT(i + 8, L.size());
          EXPECT_EQ(b.cell_max[i], rows.cell_max[size_t(rows.layout.at(x, y, z))]);
          EXPECT_EQ(cd[i], rows_cd[size_t(rows.layout.at(x, y, z))]);
          EXPECT_EQ(ds.units[i], rows_ds.units[size_t(rows.layout.at(x, y, z))]);
          for (int k = 0; k < 8; ++k) {
            const int cx = x + (k & 1), cy = y + (k >> 1 & 1), cz = z + (k >> 2);
            const VoxelRecord want = value(rows.records, rows.layout, cx, cy, cz);
            const VoxelRecord got = b.records[i + size_t(corner[k])];
            ASSERT_TRUE(got.v == want.v && got.dx == want.dx && got.dy == want.dy &&
                        got.dz == want.dz)
                << x << "," << y << "," << z << " corner " << k;
            EXPECT_EQ(ds.units[i + size_t(corner[k])],
                      value(rows_ds.units, rows_ds.layout, cx, cy, cz));
          }
        }
      }
    }
  }
  EXPECT_EQ(brick_sizes(), "2, 4, 8, 16 or 32");
  EXPECT_THROW(PaddedLayout(v.dims, GridOrder::kBricks, kMinBrickLog2 - 1), std::invalid_argument);
  EXPECT_THROW(PaddedLayout(v.dims, GridOrder::kBricks, kMaxBrickLog2 + 1), std::invalid_argument);
}

// A scratch directory removed at the end of the test.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    std::string t = (std::filesystem::temp_directory_path() / "leapcast-grid-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = t;
  }
  ~ScratchDir() { std::filesystem::remove_all(path); }
};

GridFileKey key_of(const PaddedVolume& g, uint64_t source) {
  GridFileKey k;
  k.kind = GridFileKey::kRecords;
  k.dims = g.layout.dims;
  k.elem_size = sizeof(VoxelRecord);
  k.count = g.layout.size();
  k.source = source;
  return k;
}

PaddedVolume small_grid() {
  Volume v;
  v.dims = {9, 7, 5};
  v.hu.resize(size_t(9 * 7 * 5));
  for (size_t i = 0; i < v.hu.size(); ++i) v.hu[i] = int16_t(int(i * 37 % 3000) - 1024);
  return pad_volume(v);
}

bool same_records(const VoxelRecord* a, const VoxelRecord* b, size_t n) {
  return std::memcmp(a, b, n * sizeof(VoxelRecord)) == 0;
}

TEST(GridFile, RoundTripsAndLeavesNoTemporary) {
  ScratchDir dir;
  const PaddedVolume g = small_grid();
  const std::string path = (dir.path / "v.records.grid").string();
  const GridFileKey key = key_of(g, 42);
  std::string why;
  EXPECT_EQ(map_grid_file(path, key, &why), nullptr);
  EXPECT_EQ(why, "");  // no file is not a fault
  write_grid_file(path, key, g.records.data());
  const auto m = map_grid_file(path, key, &why);
  ASSERT_NE(m, nullptr) << why;
  EXPECT_TRUE(same_records(m->data<VoxelRecord>(), g.records.data(), g.records.size()));
  EXPECT_EQ(reinterpret_cast<uintptr_t>(m->data<VoxelRecord>()) % alignof(VoxelRecord), 0u);
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
    EXPECT_EQ(e.path().filename(), "v.records.grid");
    ++files;
  }
  EXPECT_EQ(files, 1u);
  // A rewrite replaces the file while the old mapping stays valid.
  write_grid_file(path, key, g.records.data());
  EXPECT_TRUE(same_records(m->data<VoxelRecord>(), g.records.data(), g.records.size()));
}

TEST(GridFile, RefusesStaleCorruptAndTruncatedFiles) {
  ScratchDir dir;
  const PaddedVolume g = small_grid();
  const std::string path = (dir.path / "v.records.grid").string();
  const GridFileKey key = key_of(g, 42);
  write_grid_file(path, key, g.records.data());
  std::string why;
  GridFileKey other = key;
  other.source = 43;
  EXPECT_EQ(map_grid_file(path, other, &why), nullptr);
  EXPECT_NE(why.find("stale"), std::string::npos) << why;
  other = key;
  other.kind = GridFileKey::kCellMax;
  EXPECT_EQ(map_grid_file(path, other, &why), nullptr);
  EXPECT_NE(why.find("another grid layout"), std::string::npos) << why;
  other = key;
  other.unit_mm = 0.125;
  EXPECT_EQ(map_grid_file(path, other, &why), nullptr);
  EXPECT_FALSE(why.empty());

  const auto size = std::filesystem::file_size(path);
  {  // one flipped bit in the data
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(size - 20));
    char c = 0;
    f.get(c);
    f.seekp(std::streamoff(size - 20));
    f.put(char(c ^ 0x10));
  }
  EXPECT_EQ(map_grid_file(path, key, &why), nullptr);
  EXPECT_NE(why.find("corrupt"), std::string::npos) << why;

  write_grid_file(path, key, g.records.data());
  std::filesystem::resize_file(path, size - 8);
  EXPECT_EQ(map_grid_file(path, key, &why), nullptr);
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  std::filesystem::resize_file(path, 100);
  EXPECT_EQ(map_grid_file(path, key, &why), nullptr);
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;

  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << std::string(size, 'x');
  }
  EXPECT_EQ(map_grid_file(path, key, &why), nullptr);
  EXPECT_NE(why.find("not a leapcast grid file"), std::string::npos) << why;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// What prep streams into the grid cache is what the renderer would build and write itself.
TEST(GridFile, StreamedGridsAreTheBuiltOnesByteForByte) {
  ScratchDir dir;
  Volume v;
  v.dims = {11, 6, 21};  // more z than one slab of the writer
  v.hu.resize(size_t(v.dims.x) * size_t(v.dims.y) * size_t(v.dims.z));
  std::mt19937 rng(7);
  for (auto& h : v.hu) h = int16_t(int(rng() % 5200) - 1100);  // clamped values too
  const PaddedVolume g = pad_volume(v);
  const auto p = [&dir](const char* name) { return (dir.path / name).string(); };
  write_volume_grid_files(p("s.records"), p("s.cellmax"), v, 99);
  write_grid_file(p("b.records"), GridFileKey::records(v.dims, 99), g.records.data());
  write_grid_file(p("b.cellmax"), GridFileKey::cell_max(v.dims, 99), g.cell_max.data());
  EXPECT_EQ(file_bytes(p("s.records")), file_bytes(p("b.records")));
  EXPECT_EQ(file_bytes(p("s.cellmax")), file_bytes(p("b.cellmax")));

  DistanceField f;
  f.dims = v.dims;
  f.ds_mm.resize(v.hu.size());
  for (auto& d : f.ds_mm) d = float(rng() % 4000) * 0.01f - 5.0f;  // negatives are wall
  f.ds_mm[3] = std::nanf("");
  f.ds_mm[4] = 1e9f;  // saturates
  const double unit = 0.25 / 128;
  write_ds_units_grid_file(p("s.units"), f, unit);
  write_grid_file(p("b.units"), GridFileKey::ds_units(f.dims, field_key(f), unit),
                  pad_distance(f, unit).units.data());
  EXPECT_EQ(file_bytes(p("s.units")), file_bytes(p("b.units")));
  std::string why;
  EXPECT_NE(map_grid_file(p("s.units"), GridFileKey::ds_units(f.dims, field_key(f), unit), &why),
            nullptr)
      << why;
}

// A file is keyed by the code that built it too (grid_code.cmake): another build's is stale.
TEST(GridFile, AnotherCodeHashIsStale) {
  ScratchDir dir;
  const PaddedVolume g = small_grid();
  const std::string path = (dir.path / "v.records.grid").string();
  const GridFileKey key = GridFileKey::records(g.layout.dims, 42);
  EXPECT_EQ(key.code, grid_code(GridFileKey::kRecords));
  EXPECT_NE(key.code, 0u);
  EXPECT_NE(grid_code(GridFileKey::kRecords), grid_code(GridFileKey::kFieldCheck));
  write_grid_file(path, key, g.records.data());
  std::string why;
  GridFileKey other = key;
  other.code ^= 1;
  EXPECT_EQ(map_grid_file(path, other, &why), nullptr);
  EXPECT_NE(why.find("another version of the grid code (stale)"), std::string::npos) << why;
  EXPECT_NE(map_grid_file(path, key, &why), nullptr) << why;
}

// A writer that does not get all its data leaves nothing behind, not even its temporary.
TEST(GridFile, AnUnfinishedWriterLeavesNoFile) {
  ScratchDir dir;
  const PaddedVolume g = small_grid();
  const std::string path = (dir.path / "v.records.grid").string();
  const GridFileKey key = GridFileKey::records(g.layout.dims, 42);
  const size_t bytes = g.records.size() * sizeof(VoxelRecord);
  {
    GridFileWriter w(path, key);
    w.append(g.records.data(), bytes / 2);
  }
  {
    GridFileWriter w(path, key);
    w.append(g.records.data(), bytes - 8);
    EXPECT_THROW(w.commit(), std::runtime_error);
  }
  {
    GridFileWriter w(path, key);
    w.append(g.records.data(), bytes);
    EXPECT_THROW(w.append(g.records.data(), 1), std::runtime_error);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path));
  GridFileWriter w(path, key);
  w.append(g.records.data(), 100);
  w.append(reinterpret_cast<const char*>(g.records.data()) + 100, bytes - 100);
  w.commit();
  std::string why;
  EXPECT_NE(map_grid_file(path, key, &why), nullptr) << why;
}

// A grid file truncated under its mapping (another program; the cache only renames files in)
// ends the process with one line naming the file and status 2, not a SIGBUS, and removes the
// temporary of a writer that was under way. A SIGBUS that is not a fault in a grid still kills.
TEST(GridFileDeathTest, TruncatedUnderItsMappingExitsWithALineNamingIt) {
  ScratchDir dir;
  const std::string path = (dir.path / "v.cellmax.grid").string();
  const std::vector<uint16_t> data(size_t(1) << 16, 7);
  const GridFileKey key = GridFileKey::rows(GridFileKey::kCellMax, glm::ivec3(16, 16, 256),
                                            sizeof(uint16_t), data.size(), 42);
  write_grid_file(path, key, data.data());
  const auto touch_after_truncating = [&] {
    std::string why;
    const auto m = map_grid_file(path, key, &why, false);
    if (!m) std::_Exit(10);
    GridFileWriter live((dir.path / "w.records.grid").string(), key);
    live.append(data.data(), 1000);
    if (::truncate(path.c_str(), off_t(MappedGrid::kGridFileHeader)) != 0) std::_Exit(11);
    volatile uint16_t v = m->data<uint16_t>()[data.size() / 2];
    std::_Exit(v == 7 ? 12 : 13);
  };
  EXPECT_EXIT(touch_after_truncating(), ::testing::ExitedWithCode(2),
              "^leapcast: error: " + path + ": the grid file was truncated or rewritten");
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    EXPECT_EQ(e.path().filename(), "v.cellmax.grid");  // the writer's temporary is gone
  write_grid_file(path, key, data.data());
  const auto raise_elsewhere = [&] {
    std::string why;
    const auto m = map_grid_file(path, key, &why, false);
    if (!m) std::_Exit(10);
    ::raise(SIGBUS);
    std::_Exit(0);
  };
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer its own SIGBUS handler was there first: the signal goes on to it,
  // which reports the fault and exits with its status 1.
  EXPECT_EXIT(raise_elsewhere(), ::testing::ExitedWithCode(1), "AddressSanitizer: BUS");
#else
  EXPECT_EXIT(raise_elsewhere(), ::testing::KilledBySignal(SIGBUS), "");
#endif
}

// SIGTERM (and SIGINT) during a write removes the temporary, then kills as before.
TEST(GridFileDeathTest, TerminatedWriterLeavesNoTemporary) {
  ScratchDir dir;
  const std::vector<uint16_t> data(size_t(1) << 16, 7);
  const GridFileKey key = GridFileKey::rows(GridFileKey::kCellMax, glm::ivec3(16, 16, 256),
                                            sizeof(uint16_t), data.size(), 42);
  const auto terminated = [&] {
    GridFileWriter live((dir.path / "w.cellmax.grid").string(), key);
    live.append(data.data(), 1000);
    ::raise(SIGTERM);
    std::_Exit(0);
  };
  EXPECT_EXIT(terminated(), ::testing::KilledBySignal(SIGTERM), "");
  EXPECT_TRUE(std::filesystem::is_empty(dir.path));
}

// One cell-distance file per transparent prefix ever used would pile up: only the most recently
// used ones under a stem are kept, and nothing else is touched.
TEST(GridFile, OnlyTheMostRecentlyUsedCellDistanceFilesAreKept) {
  ScratchDir dir;
  const std::string stem = (dir.path / "v").string();
  const auto make = [](const std::string& path, time_t atime) {
    std::ofstream(path) << "x";
    const struct timespec t[2] = {{atime, 0}, {0, UTIME_OMIT}};
    ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), t, 0), 0);
  };
  for (int i = 0; i < 10; ++i) {
    make(GridFileNames::cell_distance(stem, 100 + i, i % 2 == 1), 1000000 + i);
  }
  make(GridFileNames::records(stem), 1);
  make((dir.path / "w.celldist-bricks-7.grid").string(), 1);            // another stem's
  mark_grid_file_used(GridFileNames::cell_distance(stem, 100, false));  // the oldest, used now
  EXPECT_EQ(evict_cell_distance_files(stem, 8), 2u);
  EXPECT_TRUE(std::filesystem::exists(GridFileNames::cell_distance(stem, 100, false)));
  EXPECT_FALSE(std::filesystem::exists(GridFileNames::cell_distance(stem, 101, true)));
  EXPECT_FALSE(std::filesystem::exists(GridFileNames::cell_distance(stem, 102, false)));
  for (int i = 3; i < 10; ++i) {
    EXPECT_TRUE(std::filesystem::exists(GridFileNames::cell_distance(stem, 100 + i, i % 2 == 1)));
  }
  EXPECT_TRUE(std::filesystem::exists(GridFileNames::records(stem)));
  EXPECT_TRUE(std::filesystem::exists(dir.path / "w.celldist-bricks-7.grid"));
  EXPECT_EQ(evict_cell_distance_files(stem, 8), 0u);
}

TEST(GridFile, ChecksumSpansChunksAndDependsOnEveryByte) {
  std::vector<uint8_t> a((size_t(8) << 20) * 2 + 12345, 7);
  const uint64_t h = content_hash(a.data(), a.size());
  EXPECT_EQ(h, content_hash(a.data(), a.size()));
  a.back() = 8;
  EXPECT_NE(h, content_hash(a.data(), a.size()));
}

}  // namespace
}  // namespace leapcast::software
