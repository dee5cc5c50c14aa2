// The library side of quadparam/mesh/image_io.h: argument checks, file writing, and the loading of the
// OpenImageIO module (see image_backend.h for why it is a module).
#include "internal/image_backend.h"

#include "internal/png_encoder.h"
#include "internal/webp_encoder.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace quadparam {
namespace internal {
namespace {

constexpr const char* module_name = "libquadparam_image_oiio.so";

// The module sits beside the shared object (or executable) that holds this code.
std::filesystem::path module_path() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&module_path), &info) != 0 && info.dli_fname != nullptr) {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::canonical(info.dli_fname, ec);
    if (!ec) return self.parent_path() / module_name;
  }
  return module_name; // the loader's search path
}

const ImageBackend* load_backend() {
  const std::filesystem::path path = module_path();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw ProcessingError("image support: cannot load " + path.string() + ": " + (err ? err : "unknown error"));
  }
  using Entry = const ImageBackend* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "quadparam_image_backend"));
  const ImageBackend* b = entry != nullptr ? entry() : nullptr;
  if (b == nullptr || b->abi_version != ImageBackend::abi)
    throw ProcessingError("image support: " + path.string() + " is not a compatible image module");
  return b; // never closed: the codecs stay loaded for the life of the process
}

//! Image or Image16.
template <class Img> void check_image_arg(const Img& image) {
  if (image.empty() ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4)
    throw std::invalid_argument("image_io: image is empty or its rgba buffer does not match width*height*4");
}

//! A format name or extension in lower case without its dot.
std::string format_name(std::string format) {
  std::transform(format.begin(), format.end(), format.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!format.empty() && format[0] == '.') format.erase(0, 1);
  return format;
}

//! "png", "jpg" or "webp" from a format name or extension; throws std::invalid_argument otherwise.
std::string normalized_format(const std::string& name) {
  const std::string format = format_name(name);
  if (format == "png") return "png";
  if (format == "jpg" || format == "jpeg") return "jpg";
  if (format == "webp") return "webp";
  throw std::invalid_argument("image_io: unsupported image format '" + format + "' (png, jpg or webp)");
}

//! An 8-bit image in a normalized format: PNG and WebP by the library, JPEG by the module.
std::vector<std::uint8_t> encode_rgba8(const Image& image, const std::string& fmt, const ImageWriteOptions& options) {
  if (fmt == "png") return encode_png(image, options);
  if (fmt == "webp") return encode_webp(image, options);
  return image_backend().encode_image(image, fmt, options);
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw ProcessingError(path + ": cannot open for writing");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) throw ProcessingError(path + ": cannot write image (disk full?)");
}
} // namespace

const ImageBackend& image_backend() {
  // A failed load is retried by the next call (and reported by it), so a background preload that
  // fails leaves the error to the call that needs the images.
  static std::mutex mutex;
  static const ImageBackend* backend = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (backend == nullptr) backend = load_backend();
  return *backend;
}

} // namespace internal

void preload_image_io() {
  try {
    (void)internal::image_backend();
  } catch (const std::exception&) {
    // reported by the first call that needs an image
  }
}

Image read_image(const std::string& path, const ImageReadOptions& options) {
  return internal::image_backend().read_image(path, options);
}

Image decode_image(std::span<const std::uint8_t> bytes, const std::string& what, const ImageReadOptions& options) {
  return internal::image_backend().decode_image(bytes, what, options);
}

std::vector<std::uint8_t> encode_image(const Image& image, const std::string& format, const ImageWriteOptions& options) {
  internal::check_image_arg(image);
  return internal::encode_rgba8(image, internal::normalized_format(format), options);
}

bool webp_encoding_available() { return internal::webp_available(); }

std::vector<std::uint8_t> encode_image(const Image16& image, const std::string& format, const ImageWriteOptions& options) {
  internal::check_image_arg(image);
  const std::string fmt = internal::format_name(format);
  if (fmt == "png") return internal::encode_png(image, options);
  if (fmt == "exr") return internal::image_backend().encode_exr16(image, options);
  throw std::invalid_argument("image_io: 16-bit images are written as png or exr, not '" + format + "'");
}

void write_image(const std::string& path, const Image16& image, const ImageWriteOptions& options) {
  internal::write_bytes(path, encode_image(image, std::filesystem::path(path).extension().string(), options));
}

void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options) {
  internal::check_image_arg(image);
  const std::string fmt = internal::normalized_format(std::filesystem::path(path).extension().string());
  internal::write_bytes(path, internal::encode_rgba8(image, fmt, options));
}

} // namespace quadparam
