#pragma once
// Private: the image codec behind quadparam/mesh/image_io.h. The OpenImageIO adapter
// (oiio_image.cpp) is built as the loadable module libquadparam_image_oiio.so, installed beside
// libquadparam.so, and opened with dlopen() on first use (image_backend.cpp): OpenImageIO links some
// 260 shared libraries whose relocation and start-up take about half a second, which commands that
// never touch an image should not pay, and which `quadparam convert` overlaps with loading the mesh
// (preload_image_io()).
#include "quadparam/mesh/image_io.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#define QUADPARAM_IMAGE_BACKEND_EXPORT __attribute__((visibility("default")))

namespace quadparam::internal {

//! The module's entry points (same compiler and standard library on both sides: C++ types pass
//! through, exceptions propagate).
struct ImageBackend {
  static constexpr int abi = 2; //!< bumped whenever this struct or a signature changes
  int abi_version;
  Image (*read_image)(const std::string& path, const ImageReadOptions& options);
  Image (*decode_image)(std::span<const std::uint8_t> bytes, const std::string& what, const ImageReadOptions& options);
  //! image already checked; format is "png" or "jpg".
  std::vector<std::uint8_t> (*encode_image)(const Image& image, const std::string& format, const ImageWriteOptions& options);
  //! image already checked: OpenEXR (half float, the 16-bit values / 65535, no colour conversion).
  std::vector<std::uint8_t> (*encode_exr16)(const Image16& image, const ImageWriteOptions& options);
};

//! The loaded backend (opened once, thread-safe).
//! \throw ProcessingError when the module cannot be found, opened or is of another ABI version.
const ImageBackend& image_backend();

} // namespace quadparam::internal

//! The module's only exported symbol.
extern "C" QUADPARAM_IMAGE_BACKEND_EXPORT const quadparam::internal::ImageBackend* quadparam_image_backend();
