#include "image_partition.hpp"

#include <algorithm>
#include <charconv>

#include "leapcast/volume.hpp"

namespace leapcast::software {

std::vector<PixelSet> partition_image(const Partition& p, int width, int height) {
  std::vector<PixelSet> tasks;
  if (p.kind == PartitionKind::kTiles) {
    for (int y = 0; y < height; y += p.tile_h) {
      for (int x = 0; x < width; x += p.tile_w) {
        tasks.push_back(
            {x, y, std::min(x + p.tile_w, width), std::min(y + p.tile_h, height), 1, 1});
      }
    }
    return tasks;
  }
  for (int j = 0; j < p.py && j < height; ++j) {
    for (int i = 0; i < p.px && i < width; ++i) tasks.push_back({i, j, width, height, p.px, p.py});
  }
  return tasks;
}

void parse_grid(const std::string& text, const std::string& what, int* w, int* h) {
  const auto bad = [&]() {
    return InputError(what + " must look like WxH with W and H in [1, 4096], got '" + text + "'");
  };
  const size_t x = text.find('x');
  if (x == std::string::npos) throw bad();
  const char* b = text.data();
  const char* e = b + text.size();
  const auto r1 = std::from_chars(b, b + x, *w);
  const auto r2 = std::from_chars(b + x + 1, e, *h);
  if (r1.ec != std::errc() || r1.ptr != b + x || r2.ec != std::errc() || r2.ptr != e) throw bad();
  if (*w < 1 || *w > 4096 || *h < 1 || *h > 4096) throw bad();
}

}  // namespace leapcast::software
