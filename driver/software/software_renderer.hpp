// The float `software` backend: a threaded CPU ray caster that follows docs/rendering-model.md.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <tbb/task_arena.h>

#include "image_partition.hpp"
#include "leapcast/params.hpp"
#include "leapcast/renderer.hpp"
#include "padded_grid.hpp"
#include "ray_kernel.hpp"
#include "zbuffer.hpp"

namespace leapcast::software {

struct FrameJob;

// RendererOptions::params: see params() (docs/params.md lists them).
class SoftwareRenderer final : public Renderer {
 public:
  explicit SoftwareRenderer(const RendererOptions& options);

  std::string name() const override { return "software"; }
  bool supports(Capability c) const override { return c == Capability::kZbufferMethod; }
  void set_volume(std::shared_ptr<const Volume> volume) override;
  void set_distance_field(std::shared_ptr<const DistanceField> field) override;
  void set_transfer_function(const TransferFunction& tf) override;
  void set_lighting(const Lighting& lighting) override;
  void set_effects(const Effects& effects) override;
  void set_grid_cache(const std::string& stem, std::function<void(const std::string&)> note,
                      uint64_t volume_key) override;
  Frame render(const Camera& camera, int width, int height) override;

  // render(), and also each ray's iterations, row-major, for tests of the iteration bound.
  Frame render_with_iterations(const Camera& camera, int width, int height,
                               std::vector<uint32_t>* iterations);

  // params "packets" (lossless leap).
  enum class Packets { kOff, kLeap, kOn };

  // The parameters it takes, and their names.
  static std::vector<ParamSpec> params();
  static std::vector<std::string> param_names();

 private:
  SoftwareRenderer(const RendererOptions& options, const ParamDict& params);
  void prepare();
  // set_volume's and prepare()'s grids: mapped from the grid cache when it holds them, else
  // built (and then kept there when a cache is set).
  PaddedVolume volume_grids(const Volume& volume);
  PaddedDistance distance_grid(const DistanceField& field, double unit_mm);
  void grid_note(const std::string& line);
  GridFileKey verdict_key(const DistanceField& field) const;
  void resolve_deferred_field();
  void keep_verdict();
  Frame render_impl(const Camera& camera, int width, int height, std::vector<uint32_t>* iterations);
  // render_impl's steps.
  struct LeapTimes {
    double cell_dist_ms = 0.0;  // building the cell distance for a new transparent prefix
    bool cell_dist_built = false;
    double cell_bricks_ms = 0.0;  // of which the per-volume brick summary, on its first frame
  };
  void set_up_job(const Camera& camera, const CameraBasis& basis, int width, int height,
                  FrameJob& job) const;
  void set_up_screen(const CameraBasis& basis, int width, int height, FrameJob& job);
  void set_up_leap(FrameJob& job, int width, int height, LeapTimes& times);
  const uint8_t* frame_cell_distance(LeapTimes& times);
  void fill_stats(const FrameJob& job, const RayStats& total, const LeapTimes& lt,
                  const ZbufferTimes& zt, bool reused, size_t tasks, FrameStats& st) const;

  Partition partition_;
  int lanes_ = 1;
  Packets packets_ = Packets::kOn;
  bool occupancy_ = true;  // params "occupancy": pure and zbuffer test each cell's maximum first
  int brick_log2_ = 0;     // params "layout" and "brick"; 0 is rows
  GridOrder grid_order() const { return brick_log2_ == 0 ? GridOrder::kRows : GridOrder::kBricks; }
  ZbufferOptions zbuffer_options_;
  tbb::task_arena arena_;

  std::string grid_cache_;        // set_grid_cache()'s stem; empty: none
  uint64_t grid_volume_key_ = 0;  // set_grid_cache()'s volume key, for the next set_volume()
  std::function<void(const std::string&)> grid_note_;
  std::string last_grid_note_;
  std::shared_ptr<const Volume> volume_;
  PaddedVolume voxels_;
  bool sobel_records_ = false;  // voxels_' difference lanes hold Sobel differences
  std::shared_ptr<const DistanceField> field_;
  TransferFunction tf_;
  Lighting lighting_;
  Effects effects_;

  // Derived state, refreshed by prepare() when its inputs changed.
  bool plan_dirty_ = true;
  bool lut_dirty_ = true;
  std::vector<LutEntry> lut_;
  std::vector<float> lut_alpha_, lut_blue_;  // lut_'s a and b, 4097 entries and one of padding
  std::vector<float> specular_;              // ks * c^shininess, kSpecularTable + 1 entries
  int transparent_max_ = -1;
  LeapPlan plan_;
  LeapCache leap_cache_;
  const DistanceField* padded_ds_source_ = nullptr;
  double padded_ds_step_ = 0.0;
  PaddedDistance padded_ds_;
  double ds_pad_ms_ = 0.0;  // pad_distance() on this frame, for the stats
  // Lossless leap: the cell distance of voxels_ for the last few transparent prefixes, most
  // recently used first. An exact one takes seconds on a patient-sized volume, and interactive
  // work toggles between a few TFs (wall, biopsy), so a toggle back must not rebuild; the brick
  // bound takes tens of milliseconds and keeps one, whose allocation the next prefix reuses.
  struct CellDistance {
    int transparent_max = -2;
    GridVector<uint8_t> field;
    std::shared_ptr<const MappedGrid> mapped;  // from the grid cache; `field` is then empty
    const uint8_t* data() const { return mapped ? mapped->data<uint8_t>() : field.data(); }
  };
  // Only the first transparent prefix of a volume is kept in the grid cache (a one-shot render,
  // or the viewer's opening TF): every prefix of an interactive edit would write a file each.
  bool cell_distance_kept_ = false;
  uint64_t volume_source_ = 0;  // content_hash of the volume's values, when a grid cache is set
  static constexpr size_t kCellDistanceCache = 3;
  bool exact_cell_distance_ = false;  // params "cell_distance"
  std::vector<CellDistance> cell_dists_;
  CellBricks cell_bricks_;  // built on the first lossless frame of a volume, bricks only

  // Biopsy reuse: the first possibly visible sample of every ray of the previous frame, valid for
  // the same rays and a TF whose transparent prefix is at least as long.
  struct ReuseKey {
    Camera camera;
    int width = 0, height = 0;
    double step_mm = 0.0;
    const Volume* volume = nullptr;
    int transparent_max = -2;
  };
  ReuseKey reuse_key_;
  std::vector<int> first_dense_;

  // The frame's set-up, kept so that a steady stream of frames allocates nothing here: the SIMD
  // walk's screen coordinates per pixel column and row (set_up_screen), the image's tasks for
  // its size, their counts, and the spare first-dense buffer of biopsy reuse.
  std::vector<double> screen_x_, screen_y_;
  std::vector<PixelSet> tasks_;
  int tasks_width_ = 0, tasks_height_ = 0;
  std::vector<RayStats> task_stats_;
  std::vector<int> first_dense_spare_;

  Zbuffer zbuffer_;  // method zbuffer: the surface and its depth image, kept across frames
};

}  // namespace leapcast::software
