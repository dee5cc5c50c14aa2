#pragma once
//! \file image_io.h
//! \brief Reading, decoding, writing and encoding 8-bit RGBA images (the library's only image I/O).
//!
//! Every image enters the library as an Image: RGBA, 8 bits per channel, sRGB-encoded colour, row 0
//! at the top. Any format OpenImageIO reads is accepted; grey and grey+alpha images are expanded,
//! RGB gets an opaque alpha, extra channels are dropped, high-bit-depth integer data is rescaled
//! and floating-point (linear) data is encoded to sRGB. Reading, decoding and JPEG encoding go
//! through OpenImageIO (src/internal/oiio_image.cpp, the only file that includes it, a module loaded
//! on first use: see src/internal/image_backend.h), and so does OpenEXR encoding of 16-bit images;
//! PNG encoding is the library's own
//! (src/internal/png_encoder.cpp, libdeflate) and needs no module, and so is WebP encoding
//! (src/internal/webp_encoder.cpp, libwebp; in builds that found libwebp: webp_encoding_available()).
//!
//! Untrusted input: the size an image header claims is checked against ImageReadOptions before
//! anything is allocated for the pixels.
//!
//! Error tiers: unreadable or invalid image data throws InputError (naming the file, or the `what`
//! label for in-memory data); a failure to write or encode throws ProcessingError.

#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace quadparam {

//! An RGBA image with 16 bits per channel (row 0 at the top), e.g. a normal map baked at 16 bits.
//! Written as 16-bit PNG or OpenEXR; there is no reader (read_image() gives RGBA8).
struct Image16 {
  int width = 0;                   //!< texels
  int height = 0;                  //!< texels
  std::vector<std::uint16_t> rgba; //!< width * height * 4 values, row-major from the top row

  bool empty() const { return width <= 0 || height <= 0; }
};

//! Bounds applied before decoding an image.
struct ImageReadOptions {
  //! Largest accepted width or height, texels.
  int max_dimension = 16384;
  //! Largest accepted width * height (16384^2 = 1 GiB of RGBA8).
  long long max_pixels = 16384LL * 16384LL;
};

//! Options of write_image() and encode_image().
struct ImageWriteOptions {
  //! DEFLATE level for PNG, 0 (stored) .. 9 (smallest); 1 is fast with most of the gain.
  int png_compression = 1;
  //! PNG row filters allowed (libpng's PNG_FILTER_* bits: none 0x08, sub 0x10, up 0x20, avg 0x40,
  //! paeth 0x80): one bit = that filter on every row; several bits, or 0 = all five, = per row the
  //! allowed filter with the smallest sum of absolute filtered bytes. Default "up": on baked normal
  //! atlases a few percent larger than the per-row choice in a fraction of the time.
  int png_filter = 0x20;
  //! JPEG quality 1 .. 100.
  int jpeg_quality = 92;
  //! WebP: lossless (VP8L: exact texels, for data such as normal maps) or lossy (VP8, YUV 4:2:0).
  bool webp_lossless = false;
  //! WebP quality 0 .. 100: lossy, the image quality; lossless, how hard the encoder tries.
  int webp_quality = 90;
  //! WebP effort 0 (fastest) .. 6 (smallest file), libwebp's `method`.
  int webp_effort = 4;
};

//! Whether this build encodes WebP (libwebp was found when it was configured).
bool webp_encoding_available();

//! Loads the image codecs now instead of on the first image call (they take about half a second to
//! load; a tool may call this on a worker thread while it reads its input). Never throws: a failure
//! is reported by the first image call. Thread-safe; later calls return at once.
void preload_image_io();

//! Reads an image file of any format OpenImageIO supports and converts it to RGBA8 sRGB.
//! \param path file to read; Image::source is set to it.
//! \param options size bounds checked before the pixels are allocated.
//! \throw InputError "<path>: <problem>" when the file is missing, unreadable, not an image or
//!        larger than the bounds.
Image read_image(const std::string& path, const ImageReadOptions& options = {});

//! Decodes an image held in memory (e.g. embedded in a GLB or a base64 data URI). The format is
//! recognised from the leading bytes (PNG, JPEG, WebP, BMP, GIF, TIFF, OpenEXR, TGA fallback).
//! \param bytes encoded image file content.
//! \param what label for messages and Image::source, e.g. "scene.glb: image 2".
//! \param options size bounds checked before the pixels are allocated.
//! \throw InputError "<what>: <problem>" when the data is not a decodable image or too large.
Image decode_image(std::span<const std::uint8_t> bytes, const std::string& what,
                   const ImageReadOptions& options = {});

//! Writes an image; the format follows the extension: .png, .jpg / .jpeg (alpha dropped) or .webp.
//! \pre image is not empty and image.rgba.size() == width * height * 4.
//! \throw std::invalid_argument when the precondition fails or the extension is neither.
//! \throw ProcessingError when the file cannot be written.
void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options = {});

//! Encodes an image to the bytes of a file in memory.
//! \param format "png", "jpg" ("jpeg" accepted) or "webp" (deterministic: single-threaded).
//! \pre image is not empty and image.rgba.size() == width * height * 4.
//! \throw std::invalid_argument when the precondition fails, the format is none of these, or it is
//!        "webp" in a build without libwebp (webp_encoding_available()) or on an image larger than
//!        16,383 texels a side.
//! \throw ProcessingError when encoding fails.
std::vector<std::uint8_t> encode_image(const Image& image, const std::string& format,
                                       const ImageWriteOptions& options = {});

//! Encodes a 16-bit image (RGB when every alpha is 65535, else RGBA) as a 16-bit PNG, or as an
//! OpenEXR file of half floats holding value / 65535 (tagged "Raw": data such as normals, no transfer
//! function; through OpenImageIO).
//! \param format "png" or "exr".
//! \pre image is not empty and image.rgba.size() == width * height * 4.
//! \throw std::invalid_argument when the precondition fails or the format is neither.
//! \throw ProcessingError when encoding fails.
std::vector<std::uint8_t> encode_image(const Image16& image, const std::string& format,
                                       const ImageWriteOptions& options = {});

//! Writes a 16-bit image; the format follows the extension: .png or .exr (see encode_image()).
//! \throw std::invalid_argument when the image is empty or inconsistent, or the extension is neither.
//! \throw ProcessingError when the file cannot be written.
void write_image(const std::string& path, const Image16& image, const ImageWriteOptions& options = {});

} // namespace quadparam
