#pragma once
// Private: the WebP encoder behind encode_image() for "webp" (quadparam/mesh/image_io.h), through
// libwebp (VP8 lossy with a lossless alpha plane when an alpha is below 255, or VP8L lossless). The
// only file that includes libwebp's headers; built without it, webp_available() is false.
#include "quadparam/mesh/image_io.h"

#include <cstdint>
#include <vector>

namespace quadparam::internal {

//! Whether this build has the WebP encoder.
bool webp_available();

//! Encodes an RGBA8 image (already checked: not empty, rgba.size() == width * height * 4) as a WebP
//! file: lossy at options.webp_quality, or lossless (options.webp_lossless; exact RGB values, also
//! under transparent texels), with options.webp_effort as libwebp's method (0 fast .. 6 smallest).
//! Single-threaded, so the bytes depend only on the image and the options.
//! \throw std::invalid_argument when the build has no WebP encoder or the image is larger than
//!        WebP's 16,383 texels a side.
//! \throw ProcessingError when libwebp fails.
std::vector<std::uint8_t> encode_webp(const Image& image, const ImageWriteOptions& options);

} // namespace quadparam::internal
