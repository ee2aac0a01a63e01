// How the image is split into tasks for the threads (the paper's image-space parallelism).
#pragma once

#include <string>
#include <vector>

namespace leapcast::software {

// The pixels x = x0, x0 + step_x, ... < x1 of rows y = y0, y0 + step_y, ... < y1.
struct PixelSet {
  int x0, y0, x1, y1, step_x, step_y;
};

enum class PartitionKind {
  kTiles,        // contiguous tiles handed out dynamically: cache-friendly, balances itself
  kInterleaved,  // the paper's static interleave: pixel (x, y) goes to processor (x mod px, y mod
                 // py)
};

struct Partition {
  PartitionKind kind = PartitionKind::kTiles;
  int tile_w = 16, tile_h = 16;  // kTiles
  int px = 4, py = 4;            // kInterleaved: the processor grid (the paper used 4x4 for 16)
};

// The tasks of a partition in a fixed order that depends only on the partition and the image
// size, never on the thread count, so per-task statistics reduce deterministically.
std::vector<PixelSet> partition_image(const Partition& p, int width, int height);

// Parses "WxH" (both in [1, 4096]); throws InputError naming `what` otherwise.
void parse_grid(const std::string& text, const std::string& what, int* w, int* h);

}  // namespace leapcast::software
