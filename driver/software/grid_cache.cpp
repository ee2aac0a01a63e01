#include "leapcast/grid_cache.hpp"

#include <filesystem>
#include <stdexcept>

#include "padded_grid.hpp"
#include "ray_kernel.hpp"

namespace leapcast {

using namespace software;

GridCacheWritten write_grid_cache(const std::string& stem, const Volume& volume,
                                  DistanceField field, const TransferFunction& tf, double step_mm,
                                  const std::function<void(double)>& progress) {
  volume.validate("grid cache: volume");
  if (field.dims != volume.dims || field.ds_mm.size() != volume.hu.size()) {
    throw std::invalid_argument("grid cache: the distance field is not the volume's");
  }
  const auto report = [&](double f) {
    if (progress) progress(f);
  };
  GridCacheWritten out;
  const auto wrote = [&out](const std::string& path) {
    out.files.push_back(path);
    out.bytes += std::filesystem::file_size(path);
  };
  report(0.0);
  // Keys as the renderer computes them: its volume_grids() and distance_grid().
  const uint64_t source = volume_content_key(volume);
  const uint64_t fkey = field_key(field);
  const std::string units = GridFileNames::ds_units(stem);
  write_ds_units_grid_file(units, field, step_mm / kDsUnitsPerStep);
  wrote(units);
  report(0.15);
  const FieldCheck check = check_distance_field(field, volume);
  if (check.ok) {
    const KeptFieldCheck kept{uint64_t(check.lumen_voxels), uint64_t(check.beyond_margin),
                              check.margin_mm, check.max_ds_mm, 1u};
    const std::string path = GridFileNames::field_check(stem);
    write_grid_file(path, GridFileKey::field_check(volume.dims, fkey, source), &kept);
    wrote(path);
  } else {
    out.note =
        "the distance field fails its check (" + check.problem + "), so its verdict is not kept";
  }
  field = DistanceField{};  // 4 bytes per voxel the rest does not need
  report(0.25);
  const std::string records = GridFileNames::records(stem);
  const std::string cell_max = GridFileNames::cell_max(stem);
  write_volume_grid_files(records, cell_max, volume, source);
  wrote(records);
  wrote(cell_max);
  report(0.85);
  const int transparent_max = tf.transparent_up_to() - Volume::kMinHu;
  if (transparent_max >= 0) {
    PaddedVolume grids;
    grids.layout = PaddedLayout(volume.dims);
    std::string why;
    grids.mapped_cell_max =
        map_grid_file(cell_max, GridFileKey::cell_max(volume.dims, source), &why);
    if (!grids.mapped_cell_max) throw std::runtime_error(cell_max + ": " + why);
    GridVector<uint8_t> dist;
    cell_distance_bricks(grids, cell_bricks(grids), transparent_max, &dist);
    const std::string path = GridFileNames::cell_distance(stem, transparent_max, false);
    write_grid_file(path, GridFileKey::cell_distance(volume.dims, source, transparent_max, false),
                    dist.data());
    wrote(path);
    evict_cell_distance_files(stem);
  }
  report(1.0);
  return out;
}

}  // namespace leapcast
