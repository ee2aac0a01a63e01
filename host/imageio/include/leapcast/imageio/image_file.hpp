// Image files through OpenImageIO.
#pragma once

#include <string>

#include "leapcast/image.hpp"

namespace leapcast::imageio {

// Writes PNG, EXR, TIFF or anything else OpenImageIO knows, chosen by extension. EXR is written as
// half float. The file is written beside the target and renamed, so no partial file remains.
void write_image(const Image& image, const std::string& path);
Image read_image(const std::string& path);

// Atomically writes text (JSON, CSV, Markdown) to a file.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace leapcast::imageio
