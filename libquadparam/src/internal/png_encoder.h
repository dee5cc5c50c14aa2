#pragma once
// Private: the PNG encoder behind encode_image() / write_image() for "png" (quadparam/mesh/image_io.h).
// 8-bit RGB (opaque images) or RGBA, non-interlaced, one IDAT chunk compressed with libdeflate. It needs no codec module, so
// a command that only writes PNG files never loads OpenImageIO for them.
#include "quadparam/mesh/image_io.h"

#include <cstdint>
#include <vector>

namespace quadparam::internal {

//! Encodes an RGBA8 image (already checked: not empty, rgba.size() == width * height * 4) as a PNG
//! file. options.png_compression (0..9) is the DEFLATE level (0: stored blocks); options.png_filter
//! selects the row filters as libpng's PNG_FILTER_* bits: one bit = that filter on every row, several
//! bits (or 0 = all five) = per row the allowed filter with the smallest sum of absolute filtered
//! bytes (libpng's heuristic).
//! \throw ProcessingError when the compressor cannot be created or fails.
std::vector<std::uint8_t> encode_png(const Image& image, const ImageWriteOptions& options);

//! The same for a 16-bit image (bit depth 16, samples big-endian; RGB when every alpha is 65535).
std::vector<std::uint8_t> encode_png(const Image16& image, const ImageWriteOptions& options);

} // namespace quadparam::internal
