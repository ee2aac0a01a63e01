#include "leapcast/prep/prep.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "leapcast/io/volume_io.hpp"
#include "leapcast/prep/phantom.hpp"

namespace leapcast::prep {
namespace {

namespace fs = std::filesystem;

Phantom small(const std::string& kind) {
  PhantomOptions o;
  o.kind = kind;
  o.dims = kind == "pipe" ? glm::ivec3{96, 96, 64} : glm::ivec3{128, 128, 112};
  return make_phantom(o);
}

float ds_at(const DistanceField& f, glm::dvec3 origin, const glm::dvec3& mm) {
  const glm::ivec3 i = glm::ivec3(glm::round((mm - origin) / f.spacing_mm));
  EXPECT_TRUE(glm::all(glm::greaterThanEqual(i, glm::ivec3(0))) &&
              glm::all(glm::lessThan(i, f.dims)));
  return f.at(i.x, i.y, i.z);
}

// A scratch directory under the system temp dir, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ =
        fs::temp_directory_path() /
        ("leapcast_prep_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(Prepare, PipeCameraLooksDownThePipeFromInside) {
  const Phantom p = small("pipe");
  std::set<std::string> stages;
  double last_distance = -1.0;
  const PrepResult r = prepare(p.volume, {}, [&](const std::string& stage, double f) {
    stages.insert(stage);
    if (stage == "distance") {
      EXPECT_GE(f, last_distance);
      last_distance = f;
    }
  });
  EXPECT_EQ(stages, (std::set<std::string>{"segment", "distance", "camera"}));
  EXPECT_EQ(last_distance, 1.0);
  EXPECT_EQ(r.field.lumen_max_hu, r.lumen.max_hu);
  EXPECT_EQ(r.field.kind, "lumen");
  EXPECT_FALSE(r.from_cache);
  const double radius = p.sidecar.at("pipe").at("inner_radius_mm");
  EXPECT_GE(ds_at(r.field, p.volume.origin_mm, r.camera.position), 0.5 * radius - 0.5);
  const glm::dvec3 forward = glm::normalize(r.camera.look_at - r.camera.position);
  EXPECT_GT(std::abs(forward.z), 0.98);
  EXPECT_NO_THROW(r.camera.validate());
  // From near one cap it looks toward the other.
  const double z0 = p.sidecar.at("pipe").at("lumen_z_mm")[0],
               z1 = p.sidecar.at("pipe").at("lumen_z_mm")[1];
  const double from_end = forward.z > 0 ? r.camera.position.z - z0 : z1 - r.camera.position.z;
  EXPECT_LT(from_end, 0.25 * (z1 - z0));
}

TEST(Prepare, ColonCameraIsInsideTheLumenAwayFromTheWall) {
  const Phantom p = small("colon");
  const PrepResult r = prepare(p.volume);
  const double rmin = p.sidecar.at("lumen").at("radius_mm_min");
  const float ds = ds_at(r.field, p.volume.origin_mm, r.camera.position);
  std::printf("colon camera Ds %.2f mm (min radius %.2f mm)\n", ds, rmin);
  EXPECT_GE(ds, 0.4 * rmin);
  // Looking along the lumen: the point one Ds ahead is open lumen too.
  const glm::dvec3 ahead =
      r.camera.position +
      static_cast<double>(ds) * glm::normalize(r.camera.look_at - r.camera.position);
  EXPECT_GT(ds_at(r.field, p.volume.origin_mm, ahead), 0.0f);
  EXPECT_NO_THROW(r.camera.validate());
}

TEST(Prepare, ChestTracheaCamera) {
  const fs::path dir = fs::path(LEAPCAST_DATA_DIR) / "chest_ct_dicom";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no " << dir;
  const Volume v = io::read_volume(dir.string());
  PrepOptions o;
  o.lumen = airway_options();
  const PrepResult r = prepare(v, o);
  const float ds = ds_at(r.field, v.origin_mm, r.camera.position);
  const glm::dvec3 forward = glm::normalize(r.camera.look_at - r.camera.position);
  std::printf("trachea camera at (%.1f %.1f %.1f) mm, Ds %.2f mm, forward (%.2f %.2f %.2f)\n",
              r.camera.position.x, r.camera.position.y, r.camera.position.z, ds, forward.x,
              forward.y, forward.z);
  EXPECT_GE(ds, 3.0f);
  EXPECT_GT(std::abs(forward.z), 0.8);  // along the trachea
}

TEST(SuggestCamera, RejectsFieldsWithoutLumen) {
  DistanceField f;
  f.dims = {4, 4, 4};
  f.ds_mm.assign(64, 0.0f);
  EXPECT_THROW(suggest_camera(f, {}), InputError);
  f.ds_mm.pop_back();
  EXPECT_THROW(suggest_camera(f, {}), InputError);
}

TEST(Cache, PathsBesideFilesAndInTheParentOfDicomFolders) {
  EXPECT_EQ(cache_paths("/a/b/scan.nii.gz").distance_field, "/a/b/scan.ds.nrrd");
  EXPECT_EQ(cache_paths("/a/b/scan.NRRD").lumen_mask, "/a/b/scan.lumen.nrrd");
  EXPECT_EQ(cache_paths("/a/b/scan.mha").manifest, "/a/b/scan.prep.json");
  EXPECT_EQ(cache_paths("/a/b/scan.v2.nhdr").distance_field, "/a/b/scan.v2.ds.nrrd");
  EXPECT_EQ(cache_paths("scan.nii").distance_field, "scan.ds.nrrd");
  EXPECT_EQ(cache_paths("/a/b/scan.nii", "/tmp/c").distance_field, "/tmp/c/scan.ds.nrrd");
  TempDir tmp;
  const fs::path folder = tmp.path() / "series";
  fs::create_directories(folder);
  EXPECT_EQ(cache_paths(folder.string()).distance_field, (tmp.path() / "series.ds.nrrd").string());
  EXPECT_EQ(cache_paths(folder.string() + "/").distance_field,
            (tmp.path() / "series.ds.nrrd").string());
  EXPECT_THROW(cache_paths(""), InputError);
}

TEST(Cache, HashIsThreadIndependentAndSeesEveryVoxel) {
  Phantom p = small("pipe");
  const uint64_t h = volume_hash(p.volume);
  uint64_t h1 = 0;
  tbb::task_arena(1).execute([&] { h1 = volume_hash(p.volume); });
  EXPECT_EQ(h, h1);
  p.volume.hu.back() += 1;
  EXPECT_NE(volume_hash(p.volume), h);
  p.volume.hu.back() -= 1;
  p.volume.spacing_mm.z = 1.25;
  EXPECT_NE(volume_hash(p.volume), h);
}

TEST(Cache, ReusesMatchingFieldsAndRecomputesOtherwise) {
  TempDir tmp;
  Phantom p = small("pipe");
  const std::string path = (tmp.path() / "pipe.nrrd").string();
  const PrepResult first = prepare_cached(path, p.volume);
  EXPECT_FALSE(first.from_cache);
  const CachePaths cp = cache_paths(path);
  EXPECT_TRUE(fs::is_regular_file(cp.distance_field));
  EXPECT_TRUE(fs::is_regular_file(cp.lumen_mask));
  EXPECT_TRUE(fs::is_regular_file(cp.manifest));

  const PrepResult second = prepare_cached(path, p.volume);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.field.ds_mm, first.field.ds_mm);
  EXPECT_EQ(second.field.lumen_max_hu, first.field.lumen_max_hu);
  EXPECT_EQ(second.mask, first.mask);
  EXPECT_EQ(second.lumen.voxels, first.lumen.voxels);
  EXPECT_EQ(second.camera.position, first.camera.position);

  PrepOptions other;
  other.lumen.threshold_hu = -800;
  const PrepResult third = prepare_cached(path, p.volume, other);
  EXPECT_FALSE(third.from_cache);
  EXPECT_EQ(third.field.lumen_threshold_hu, -800);

  p.volume.hu[p.volume.index(48, 48, 30)] = 500;  // a speck in the lumen changes the data
  const PrepResult fourth = prepare_cached(path, p.volume, other);
  EXPECT_FALSE(fourth.from_cache);
  EXPECT_TRUE(prepare_cached(path, p.volume, other).from_cache);

  std::ofstream(cp.manifest) << "{ not json";
  EXPECT_FALSE(prepare_cached(path, p.volume, other).from_cache);

  const fs::path elsewhere = tmp.path() / "cache";
  const PrepResult moved = prepare_cached(path, p.volume, other, elsewhere.string());
  EXPECT_FALSE(moved.from_cache);
  EXPECT_TRUE(fs::is_regular_file(elsewhere / "pipe.ds.nrrd"));
}

}  // namespace
}  // namespace leapcast::prep
