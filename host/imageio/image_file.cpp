#include "leapcast/imageio/image_file.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string_view>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "leapcast/io/output_file.hpp"
#include "leapcast/volume.hpp"

namespace leapcast::imageio {

namespace {

// OpenImageIO's messages may span lines; the CLI promises one.
std::string io_one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

// A frame is premultiplied (driver/include/leapcast/image.hpp); 8-bit formats such as PNG store
// straight alpha. OpenImageIO's own conversion truncates, which loses up to one step of colour;
// rounding to nearest here makes the stored value u satisfy |u - c*255/a| <= 1/2, so
// premultiplied_from_straight() gives back c exactly (u*a/255 lies within a/510 < 1/2 of c).
std::vector<uint8_t> straight_from_premultiplied(const std::vector<uint8_t>& rgba) {
  std::vector<uint8_t> out(rgba);
  for (size_t i = 0; i + 3 < out.size(); i += 4) {
    const unsigned a = out[i + 3];
    for (size_t c = 0; c < 3; ++c) {
      out[i + c] =
          a == 0 ? 0 : static_cast<uint8_t>(std::min(255u, (510u * out[i + c] + a) / (2 * a)));
    }
  }
  return out;
}

void premultiplied_from_straight(std::vector<uint8_t>& rgba) {
  for (size_t i = 0; i + 3 < rgba.size(); i += 4) {
    const unsigned a = rgba[i + 3];
    for (size_t c = 0; c < 3; ++c)
      rgba[i + c] = static_cast<uint8_t>((2 * rgba[i + c] * a + 255) / 510);
  }
}

}  // namespace

namespace {

// Encodes into memory (or, for a format that cannot write through an IOProxy, into a private
// temporary that is read back) so that the bytes reach the target through io::AtomicFile like
// every other output: one place decides how a device, a FIFO or a regular file is written.
std::vector<unsigned char> encode(const Image& image, const std::string& path,
                                  io::OutputKind kind) {
  auto out = OIIO::ImageOutput::create(path);
  // A device or FIFO usually has no extension (`-o /dev/null`, `-o /dev/stdout`): PNG then.
  if (!out && kind == io::OutputKind::stream) out = OIIO::ImageOutput::create("stream.png");
  if (!out) {
    throw InputError(path + ": no image format for this extension (" + OIIO::geterror() + ")");
  }
  const std::string fmt = out->format_name();
  const bool is_float = fmt == "openexr";
  OIIO::ImageSpec spec(image.width, image.height, 4,
                       is_float ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.attribute("Software", "leapcast");
  // The 8-bit path hands OpenImageIO straight alpha, converted with rounding (see above).
  if (!is_float) spec.attribute("oiio:UnassociatedAlpha", 1);
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput memory(bytes);
  std::string scratch;
  const bool in_memory = out->supports("ioproxy") && out->set_ioproxy(&memory);
  if (in_memory) {
    scratch = "stream." + std::string(out->format_name());  // names the format; never opened
  } else {
    const std::string ext = std::filesystem::path(path).extension().string();
    std::string tmpl =
        (std::filesystem::temp_directory_path() / ("leapcast-XXXXXX" + ext)).string();
    const int fd = ::mkstemps(tmpl.data(), static_cast<int>(ext.size()));
    if (fd < 0) throw InputError(path + ": cannot create a scratch file to encode into");
    ::close(fd);
    scratch = tmpl;
  }
  const auto drop_scratch = [&] {
    if (!in_memory) std::filesystem::remove(scratch);
  };
  if (!out->open(scratch, spec)) {
    drop_scratch();
    throw InputError(path + ": cannot encode: " + io_one_line(out->geterror()));
  }
  bool ok = true;
  if (is_float) {
    std::vector<float> f(image.rgba.size());
    for (size_t i = 0; i < f.size(); ++i) f[i] = float(image.rgba[i]) / 255.0f;
    ok = out->write_image(OIIO::TypeDesc::FLOAT, f.data());
  } else {
    ok = out->write_image(OIIO::TypeDesc::UINT8, straight_from_premultiplied(image.rgba).data());
  }
  ok = out->close() && ok;
  if (!ok) {
    drop_scratch();
    throw InputError(path + ": cannot encode: " + io_one_line(out->geterror()));
  }
  if (!in_memory) {
    std::ifstream in(scratch, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    const bool read_ok = !in.bad();
    drop_scratch();
    if (!read_ok) throw InputError(path + ": cannot read back the encoded image");
  }
  return bytes;
}

}  // namespace

void write_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path + ": empty image");
  const io::OutputKind kind = io::output_kind(path);  // a bad target fails before the work
  const std::vector<unsigned char> bytes = encode(image, path, kind);
  io::write_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Image read_image(const std::string& path) {
  // Straight alpha as stored, premultiplied here with rounding: the exact inverse of write_image.
  OIIO::ImageSpec hint;
  hint.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &hint);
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
  // Formats that store premultiplied alpha (EXR, most TIFFs) do not set the attribute.
  if (spec.nchannels == 4 && spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0) {
    premultiplied_from_straight(img.rgba);
  }
  return img;
}

void write_text_file(const std::string& path, const std::string& text) {
  io::write_file(path, text);
}

}  // namespace leapcast::imageio
