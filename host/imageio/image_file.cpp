#include "leapcast/imageio/image_file.hpp"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "leapcast/volume.hpp"

namespace leapcast::imageio {

namespace fs = std::filesystem;

namespace {

// A temporary path beside the target that keeps its extension, so OpenImageIO picks the format.
std::string temp_beside(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / (".tmp" + std::to_string(::getpid()) + "." + p.filename().string()))
      .string();
}

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write: " + ec.message());
  }
}

}  // namespace

void write_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path + ": empty image");
  const std::string tmp = temp_beside(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    throw InputError(path + ": no image format for this extension (" + OIIO::geterror() + ")");
  }
  const std::string fmt = out->format_name();
  const bool is_float = fmt == "openexr";
  OIIO::ImageSpec spec(image.width, image.height, 4,
                       is_float ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.attribute("Software", "leapcast");
  if (!out->open(tmp, spec)) {
    throw InputError(path + ": cannot open for writing: " + out->geterror());
  }
  bool ok = true;
  if (is_float) {
    std::vector<float> f(image.rgba.size());
    for (size_t i = 0; i < f.size(); ++i) f[i] = float(image.rgba[i]) / 255.0f;
    ok = out->write_image(OIIO::TypeDesc::FLOAT, f.data());
  } else {
    ok = out->write_image(OIIO::TypeDesc::UINT8, image.rgba.data());
  }
  ok = out->close() && ok;
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError(path + ": write failed: " + out->geterror());
  }
  commit(tmp, path);
}

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path + ": cannot read image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  Image img(spec.width, spec.height);
  std::vector<uint8_t> buf(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, buf.data())) {
    throw InputError(path + ": cannot decode image: " + in->geterror());
  }
  for (size_t i = 0; i < static_cast<size_t>(spec.width) * spec.height; ++i) {
    for (int c = 0; c < 4; ++c) {
      img.rgba[i * 4 + c] = c < spec.nchannels ? buf[i * spec.nchannels + c]
                                               : (c == 3 ? 255 : buf[i * spec.nchannels]);
    }
  }
  in->close();
  return img;
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = temp_beside(path);
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open for writing");
    f << text;
    f.flush();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path + ": write failed");
    }
  }
  commit(tmp, path);
}

}  // namespace leapcast::imageio
