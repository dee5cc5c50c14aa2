// OpenImageIO adapter: the library's only image reader/writer (quadparam/mesh/image_io.h).
// Not from the paper; it serves the colour sources of §6 (textures baked onto the patches).
// Built as the loadable module libquadparam_image_oiio.so, which the library opens on first use
// (image_backend.cpp): OpenImageIO pulls in some 260 shared libraries whose start-up costs about half
// a second, which commands without images should not pay and `convert` overlaps with loading.
// Rules: sizes are checked against ImageReadOptions before the pixel buffer is allocated; alpha is
// kept unassociated both ways (OIIO would premultiply PNG alpha on read and un-premultiply on write);
// float (linear) data is encoded to sRGB; in-memory data is decoded through an IOMemReader proxy
// (or a private temporary file when a format plugin does not take proxies).
#include "internal/image_backend.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include <unistd.h>

namespace quadparam {
namespace {

namespace fs = std::filesystem;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

//! One line of OIIO's (possibly multi-line) error text.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  if (s.size() > 300) s = s.substr(0, 300) + "...";
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

float linear_to_srgb(float x) {
  if (!(x > 0.0f)) return 0.0f; // also NaN
  if (x >= 1.0f) return 1.0f;
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

std::uint8_t to_byte(float x) {
  if (!(x > 0.0f)) return 0;
  if (x >= 1.0f) return 255;
  return static_cast<std::uint8_t>(std::lround(x * 255.0f));
}

//! Reads subimage 0 of an opened input into an RGBA8 image, checking the bounds first.
Image read_opened(ImageInput& in, const std::string& what, const ImageReadOptions& options) {
  const ImageSpec& spec = in.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.depth < 1)
    throw InputError(what, "image has no pixels (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ")");
  if (spec.depth != 1) throw InputError(what, "volume images are not supported");
  if (spec.nchannels < 1) throw InputError(what, "image has no channels");
  if (spec.width > options.max_dimension || spec.height > options.max_dimension ||
      static_cast<long long>(spec.width) * spec.height > options.max_pixels)
    throw InputError(what, "image is too large (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                               ", limit " + std::to_string(options.max_dimension) + " per side)");
  const int w = spec.width, h = spec.height;
  const int nch = std::min(spec.nchannels, 4);
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const bool is_float = spec.format.basetype == TypeDesc::FLOAT || spec.format.basetype == TypeDesc::HALF ||
                        spec.format.basetype == TypeDesc::DOUBLE;
  const std::string colorspace = lower(spec.get_string_attribute("oiio:ColorSpace"));
  const bool encode_srgb = is_float && colorspace != "srgb";
  // Which channel is alpha (OIIO reports it; default: the 2nd of 2 or the 4th of 4).
  int alpha = spec.alpha_channel;
  if (alpha < 0 || alpha >= nch) alpha = (nch == 2 || nch == 4) ? nch - 1 : -1;

  Image image;
  image.width = w;
  image.height = h;
  image.source = what;
  image.rgba.resize(n * 4);
  // Decoded in bands of rows so the temporary buffer stays small whatever the image size.
  constexpr int band = 64;
  std::vector<float> fvalues;
  std::vector<std::uint8_t> bvalues;
  const std::size_t band_values = static_cast<std::size_t>(w) * band * static_cast<std::size_t>(nch);
  if (is_float) fvalues.resize(band_values);
  else bvalues.resize(band_values);
  for (int y0 = 0; y0 < h; y0 += band) {
    const int y1 = std::min(h, y0 + band);
    const bool ok = is_float ? in.read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, nch, TypeDesc::FLOAT, fvalues.data())
                             : in.read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, nch, TypeDesc::UINT8, bvalues.data());
    if (!ok) throw InputError(what, "cannot decode image: " + one_line(in.geterror()));
    const std::size_t count = static_cast<std::size_t>(w) * static_cast<std::size_t>(y1 - y0);
    for (std::size_t q = 0; q < count; ++q) {
      std::uint8_t* dst = &image.rgba[(static_cast<std::size_t>(y0) * w + q) * 4];
      float rgba[4] = {0, 0, 0, 1};
      const std::size_t base = q * static_cast<std::size_t>(nch);
      auto value = [&](int c) { return is_float ? fvalues[base + c] : bvalues[base + c] / 255.0f; };
      if (nch <= 2) {
        rgba[0] = rgba[1] = rgba[2] = value(0);
      } else {
        rgba[0] = value(0);
        rgba[1] = value(1);
        rgba[2] = value(2);
      }
      if (alpha >= 0) rgba[3] = value(alpha);
      if (!is_float) {
        // Exact byte copy for 8-bit data.
        for (int c = 0; c < 3; ++c) dst[c] = bvalues[base + (nch <= 2 ? 0 : c)];
        dst[3] = alpha >= 0 ? bvalues[base + alpha] : 255;
      } else {
        for (int c = 0; c < 3; ++c) dst[c] = to_byte(encode_srgb ? linear_to_srgb(rgba[c]) : rgba[c]);
        dst[3] = to_byte(rgba[3]);
      }
    }
  }
  return image;
}

//! Config for ImageInput: keep alpha as stored.
ImageSpec read_config() {
  ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  return config;
}

//! A private temporary file, removed on destruction.
class TempFile {
public:
  explicit TempFile(const std::string& extension) {
    static std::atomic<unsigned long long> counter{0};
    path_ = fs::temp_directory_path() /
            ("quadparam-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1)) + extension);
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const fs::path& path() const { return path_; }

private:
  fs::path path_;
};

//! File extension OIIO should use for in-memory data, from its magic bytes; empty if unknown.
std::string sniff_extension(std::span<const std::uint8_t> b) {
  auto starts = [&](std::initializer_list<int> magic, std::size_t at = 0) {
    if (b.size() < at + magic.size()) return false;
    std::size_t i = at;
    for (int m : magic)
      if (b[i++] != static_cast<std::uint8_t>(m)) return false;
    return true;
  };
  if (starts({0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A})) return ".png";
  if (starts({0xFF, 0xD8, 0xFF})) return ".jpg";
  if (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) return ".webp";
  if (starts({'B', 'M'})) return ".bmp";
  if (starts({'G', 'I', 'F', '8'})) return ".gif";
  if (starts({'I', 'I', 0x2A, 0x00}) || starts({'M', 'M', 0x00, 0x2A})) return ".tif";
  if (starts({0x76, 0x2F, 0x31, 0x01})) return ".exr";
  if (starts({'#', '?'})) return ".hdr";
  return "";
}

//! CRC-32 (ISO 3309, as PNG uses it).
std::uint32_t crc32(const std::uint8_t* data, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

//! Checks the chunk structure of a PNG (lengths inside the data, CRCs, IHDR first, IEND present)
//! and its declared size, so that libpng (which prints its errors to stderr in OIIO 2.4) only sees
//! structurally sound files.
void check_png(std::span<const std::uint8_t> b, const std::string& what, const ImageReadOptions& options) {
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) | (std::uint32_t(b[at + 2]) << 8) | b[at + 3];
  };
  std::size_t at = 8;
  bool first = true, has_idat = false;
  while (true) {
    if (at + 12 > b.size()) throw InputError(what, "truncated PNG (no IEND chunk)");
    const std::uint32_t length = be32(at);
    if (length > b.size() - at - 12) throw InputError(what, "truncated PNG (chunk runs past the end of the data)");
    const std::uint8_t* type = &b[at + 4];
    for (int k = 0; k < 4; ++k)
      if (!std::isalpha(type[k])) throw InputError(what, "corrupt PNG (invalid chunk type)");
    if (crc32(type, length + 4) != be32(at + 8 + length)) throw InputError(what, "corrupt PNG (chunk CRC mismatch)");
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (first) {
      if (name != "IHDR" || length != 13) throw InputError(what, "corrupt PNG (IHDR is not the first chunk)");
      const std::uint32_t w = be32(at + 8), h = be32(at + 12);
      if (w == 0 || h == 0) throw InputError(what, "image has no pixels");
      if (w > static_cast<std::uint32_t>(options.max_dimension) || h > static_cast<std::uint32_t>(options.max_dimension) ||
          static_cast<long long>(w) * h > options.max_pixels)
        throw InputError(what, "image is too large (" + std::to_string(w) + "x" + std::to_string(h) + ", limit " +
                                   std::to_string(options.max_dimension) + " per side)");
      first = false;
    }
    if (name == "IDAT") has_idat = true;
    if (name == "IEND") break;
    at += 12 + length;
  }
  if (!has_idat) throw InputError(what, "corrupt PNG (no image data)");
}

//! Writes through an already created output (file or proxy already attached).
void write_opened(ImageOutput& out, const std::string& name, const Image& image, const std::string& format,
                  const ImageWriteOptions& options, const std::string& what) {
  const bool jpg = format == "jpg";
  // An opaque image is written as RGB: a quarter less to compress and store (every baked atlas is).
  bool opaque = true;
  for (std::size_t i = 3; opaque && i < image.rgba.size(); i += 4) opaque = image.rgba[i] == 255;
  ImageSpec spec(image.width, image.height, jpg || opaque ? 3 : 4, TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (jpg) {
    spec.attribute("Compression", "jpeg:" + std::to_string(std::clamp(options.jpeg_quality, 1, 100)));
  } else {
    if (!opaque) {
      spec.alpha_channel = 3;
      spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    spec.attribute("png:compressionLevel", std::clamp(options.png_compression, 0, 9));
    if (options.png_filter > 0) spec.attribute("png:filter", options.png_filter & 0xF8);
  }
  if (!out.open(name, spec)) throw ProcessingError(what + ": cannot write image: " + one_line(out.geterror()));
  const OIIO::stride_t xstride = 4;
  if (!out.write_image(TypeDesc::UINT8, image.rgba.data(), xstride)) {
    const std::string err = one_line(out.geterror());
    out.close();
    throw ProcessingError(what + ": cannot write image: " + err);
  }
  if (!out.close()) throw ProcessingError(what + ": cannot write image: " + one_line(out.geterror()));
}

Image oiio_read_image(const std::string& path, const ImageReadOptions& options) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such image file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, not an image");
  if (!fs::is_regular_file(st)) throw InputError(path, "not a regular file");
  if (fs::file_size(path, ec) == 0 || ec) throw InputError(path, "empty image file");
  {
    // PNG files are checked structurally first (see check_png).
    std::ifstream f(path, std::ios::binary);
    char magic[8] = {};
    f.read(magic, 8);
    const std::span<const std::uint8_t> head(reinterpret_cast<const std::uint8_t*>(magic), static_cast<std::size_t>(f.gcount()));
    if (sniff_extension(head) == ".png") {
      f.seekg(0);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      check_png(bytes, path, options);
    }
  }
  const ImageSpec config = read_config();
  auto in = ImageInput::open(path, &config);
  if (!in) throw InputError(path, "cannot read image: " + one_line(OIIO::geterror()));
  Image image = read_opened(*in, path, options);
  in->close();
  return image;
}

Image oiio_decode_image(std::span<const std::uint8_t> bytes, const std::string& what, const ImageReadOptions& options) {
  if (bytes.empty()) throw InputError(what, "empty image data");
  std::string ext = sniff_extension(bytes);
  if (ext == ".png") check_png(bytes, what, options);
  if (ext.empty()) ext = ".tga"; // TGA has no magic number; the last format worth trying
  const std::string name = "embedded" + ext;
  const ImageSpec config = read_config();
  {
    OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
    ImageSpec proxy_config = config;
    OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
    proxy_config.attribute("oiio:ioproxy", TypeDesc::PTR, &proxy_ptr);
    auto in = ImageInput::create(name, false, &proxy_config, &proxy);
    if (in && in->supports("ioproxy")) {
      ImageSpec spec;
      if (!in->open(name, spec, proxy_config)) throw InputError(what, "cannot decode image: " + one_line(in->geterror()));
      Image image = read_opened(*in, what, options);
      in->close();
      return image;
    }
    (void)OIIO::geterror();
  }
  TempFile temp(ext);
  {
    std::ofstream f(temp.path(), std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw InputError(what, "cannot stage image data in a temporary file");
  }
  auto file_in = ImageInput::open(temp.path().string(), &config);
  if (!file_in) throw InputError(what, "cannot decode image: " + one_line(OIIO::geterror()));
  Image image = read_opened(*file_in, what, options);
  file_in->close();
  return image;
}

// image is valid and fmt is "png" or "jpg" (checked by the library's encode_image()).
std::vector<std::uint8_t> oiio_encode_image(const Image& image, const std::string& fmt, const ImageWriteOptions& options) {
  const std::string name = "encoded." + fmt;
  auto out = ImageOutput::create(name);
  if (!out) throw ProcessingError("image_io: no " + fmt + " writer: " + one_line(OIIO::geterror()));
  if (out->supports("ioproxy")) {
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput proxy(buffer);
    if (!out->set_ioproxy(&proxy)) throw ProcessingError("image_io: cannot encode " + fmt + ": " + one_line(out->geterror()));
    write_opened(*out, name, image, fmt, options, "encoding " + fmt);
    out.reset();
    return std::vector<std::uint8_t>(buffer.begin(), buffer.end());
  }
  out.reset();
  TempFile temp("." + fmt);
  auto file_out = ImageOutput::create(temp.path().string());
  if (!file_out) throw ProcessingError("image_io: no " + fmt + " writer: " + one_line(OIIO::geterror()));
  write_opened(*file_out, temp.path().string(), image, fmt, options, "encoding " + fmt);
  file_out.reset();
  std::ifstream f(temp.path(), std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw ProcessingError("image_io: encoding " + fmt + " produced no data");
  return bytes;
}

// image is valid (checked by the library's encode_image()).
std::vector<std::uint8_t> oiio_encode_exr16(const Image16& image, const ImageWriteOptions&) {
  bool opaque = true;
  for (std::size_t i = 3; opaque && i < image.rgba.size(); i += 4) opaque = image.rgba[i] == 65535;
  ImageSpec spec(image.width, image.height, opaque ? 3 : 4, TypeDesc::HALF);
  spec.attribute("oiio:ColorSpace", "Raw"); // data, not colour: no transfer function
  spec.attribute("compression", "zip");
  if (!opaque) spec.alpha_channel = 3;
  TempFile temp(".exr");
  auto out = ImageOutput::create(temp.path().string());
  if (!out) throw ProcessingError("image_io: no exr writer: " + one_line(OIIO::geterror()));
  if (!out->open(temp.path().string(), spec)) throw ProcessingError("encoding exr: cannot write image: " + one_line(out->geterror()));
  // UINT16 data is read as 0..1 and converted to half by OpenImageIO.
  if (!out->write_image(TypeDesc::UINT16, image.rgba.data(), 4 * sizeof(std::uint16_t))) {
    const std::string err = one_line(out->geterror());
    out->close();
    throw ProcessingError("encoding exr: cannot write image: " + err);
  }
  if (!out->close()) throw ProcessingError("encoding exr: cannot write image: " + one_line(out->geterror()));
  out.reset();
  std::ifstream f(temp.path(), std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw ProcessingError("image_io: encoding exr produced no data");
  return bytes;
}

constexpr internal::ImageBackend backend{internal::ImageBackend::abi, &oiio_read_image, &oiio_decode_image,
                                         &oiio_encode_image, &oiio_encode_exr16};

} // namespace
} // namespace quadparam

extern "C" QUADPARAM_IMAGE_BACKEND_EXPORT const quadparam::internal::ImageBackend* quadparam_image_backend() {
  return &quadparam::backend;
}
