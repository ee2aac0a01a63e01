// Writing the software renderer's grid cache ahead of the first render (docs/preprocessing.md,
// "The grid cache"): `leapcast prep` keeps the grids a one-shot render would otherwise build and
// write itself, so that render maps them from the start.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "leapcast/fields.hpp"
#include "leapcast/transfer_function.hpp"
#include "leapcast/volume.hpp"

namespace leapcast {

struct GridCacheWritten {
  std::vector<std::string> files;  // the paths written, in order
  uint64_t bytes = 0;              // their sizes together
  std::string note;                // why a file was left out (the field failed its check), or ""
};

// Writes, under the prep-cache stem `stem`, the files Renderer::set_grid_cache(stem) maps for a
// render of `volume` with `field` (a prep result: Ds of the lumen) at `step_mm` with a TF whose
// transparent prefix is `tf`'s: the records and cell_max, the Ds units, the field check's verdict
// (when the field passes it) and the cell distance of that prefix (the bricks bound). The records
// and Ds units are written a few slices at a time and `field` is released once they are, so
// beyond `volume` this holds at most cell_max (mapped back from its file) and the cell distance,
// 3 bytes per voxel. Throws std::runtime_error naming the file when one cannot be written; the
// files written before it stay (each is whole and checked by its reader).
GridCacheWritten write_grid_cache(const std::string& stem, const Volume& volume,
                                  DistanceField field, const TransferFunction& tf, double step_mm,
                                  const std::function<void(double)>& progress = {});

}  // namespace leapcast
