// PNG encoding (PNG specification, 2nd edition: signature, IHDR, IDAT, IEND; filter method 0, the
// five adaptive filter types) with DEFLATE from libdeflate.
#include "internal/png_encoder.h"

#include <libdeflate.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

namespace quadparam::internal {
namespace {

// libpng's PNG_FILTER_* bits, in filter-type order 0..4 (none, sub, up, average, paeth).
constexpr std::array<int, 5> filter_bits{0x08, 0x10, 0x20, 0x40, 0x80};

void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

// Appends a chunk: length, type, data, CRC-32 over type and data.
void put_chunk(std::vector<std::uint8_t>& out, const char type[4], const std::uint8_t* data, std::size_t n) {
  put_be32(out, static_cast<std::uint32_t>(n));
  const std::size_t at = out.size();
  out.insert(out.end(), type, type + 4);
  if (n > 0) out.insert(out.end(), data, data + n);
  put_be32(out, static_cast<std::uint32_t>(libdeflate_crc32(0, out.data() + at, n + 4)));
}

std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  return static_cast<std::uint8_t>(pb <= pc ? b : c);
}

// Filters one row (n bytes, prev = the row above or nullptr for the first) with filter type f into out.
// bpp: bytes per pixel (3 or 4 at 8 bits per sample, 6 or 8 at 16).
void filter_row(int f, const std::uint8_t* row, const std::uint8_t* prev, std::size_t n, std::size_t bpp, std::uint8_t* out) {
  auto up = [&](std::size_t i) -> int { return prev ? prev[i] : 0; };
  auto left = [&](std::size_t i) -> int { return i >= bpp ? row[i - bpp] : 0; };
  auto upleft = [&](std::size_t i) -> int { return prev && i >= bpp ? prev[i - bpp] : 0; };
  switch (f) {
  case 0: std::memcpy(out, row, n); break;
  case 1:
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - left(i));
    break;
  case 2:
    if (prev == nullptr) std::memcpy(out, row, n);
    else
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - prev[i]);
    break;
  case 3:
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - ((left(i) + up(i)) >> 1));
    break;
  default:
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - paeth(left(i), up(i), upleft(i)));
    break;
  }
}

// libpng's heuristic: the sum of the filtered bytes read as signed values, in absolute value.
std::size_t row_cost(const std::uint8_t* b, std::size_t n) {
  std::size_t s = 0;
  for (std::size_t i = 0; i < n; ++i) s += static_cast<std::size_t>(std::abs(static_cast<int>(static_cast<std::int8_t>(b[i]))));
  return s;
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// Encodes w x h pixels of `channels` (3 or 4) samples of `depth` bits (8 or 16); pack(y, out) writes
// row y's samples as PNG orders them (big-endian for 16 bits) into out (w * channels * depth / 8 bytes).
template <class Pack>
std::vector<std::uint8_t> encode_rows(std::size_t w, std::size_t h, int channels, int depth, const ImageWriteOptions& options,
                                      Pack&& pack) {
  const std::size_t bpp = static_cast<std::size_t>(channels * depth / 8); // filter unit: bytes per pixel
  const std::size_t row_bytes = w * bpp, stride = row_bytes + 1;
  std::vector<int> allowed;
  for (int f = 0; f < 5; ++f)
    if (options.png_filter == 0 || (options.png_filter & filter_bits[f]) != 0) allowed.push_back(f);
  if (allowed.empty()) allowed.push_back(0);

  // Filtered scanlines: one filter-type byte, then the row.
  std::vector<std::uint8_t> raw(stride * h);
  std::vector<std::uint8_t> trial(allowed.size() > 1 ? row_bytes : 0);
  std::vector<std::uint8_t> packed(2 * row_bytes); // this row and the one above
  for (std::size_t y = 0; y < h; ++y) {
    std::uint8_t* row = packed.data() + (y % 2) * row_bytes;
    pack(y, row);
    const std::uint8_t* prev = y > 0 ? packed.data() + ((y + 1) % 2) * row_bytes : nullptr;
    std::uint8_t* out = raw.data() + y * stride;
    int best = allowed[0];
    if (allowed.size() > 1) {
      std::size_t best_cost = ~std::size_t{0};
      for (int f : allowed) {
        filter_row(f, row, prev, row_bytes, bpp, trial.data());
        const std::size_t c = row_cost(trial.data(), row_bytes);
        if (c < best_cost) {
          best_cost = c;
          best = f;
        }
      }
    }
    out[0] = static_cast<std::uint8_t>(best);
    filter_row(best, row, prev, row_bytes, bpp, out + 1);
  }

  const int level = std::clamp(options.png_compression, 0, 9);
  std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(libdeflate_alloc_compressor(level));
  if (!compressor) throw ProcessingError("image_io: cannot create a PNG compressor");
  std::vector<std::uint8_t> idat(libdeflate_zlib_compress_bound(compressor.get(), raw.size()));
  const std::size_t n = libdeflate_zlib_compress(compressor.get(), raw.data(), raw.size(), idat.data(), idat.size());
  if (n == 0) throw ProcessingError("image_io: PNG compression failed");

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}; // signature
  png.reserve(n + 64);
  // IHDR: width, height, bit depth, colour type 2 (RGB) or 6 (RGBA), deflate, filter method 0, no
  // interlace. No colour-space chunk: glTF readers ignore them, USD names the space in the material.
  std::array<std::uint8_t, 13> ihdr{};
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = static_cast<std::uint8_t>(w >> (24 - 8 * i));
    ihdr[4 + i] = static_cast<std::uint8_t>(h >> (24 - 8 * i));
  }
  ihdr[8] = static_cast<std::uint8_t>(depth);
  ihdr[9] = channels == 3 ? 2 : 6;
  put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(png, "IDAT", idat.data(), n);
  put_chunk(png, "IEND", nullptr, 0);
  return png;
}

} // namespace

// An opaque image is stored as RGB (colour type 2): a quarter less to compress and store (every baked
// atlas is opaque); otherwise RGBA (colour type 6, unassociated alpha as PNG defines it).
std::vector<std::uint8_t> encode_png(const Image& image, const ImageWriteOptions& options) {
  const std::size_t w = static_cast<std::size_t>(image.width), h = static_cast<std::size_t>(image.height);
  bool opaque = true;
  for (std::size_t i = 3; opaque && i < image.rgba.size(); i += 4) opaque = image.rgba[i] == 255;
  return encode_rows(w, h, opaque ? 3 : 4, 8, options, [&](std::size_t y, std::uint8_t* out) {
    const std::uint8_t* row = image.rgba.data() + y * w * 4;
    if (!opaque) {
      std::memcpy(out, row, w * 4);
      return;
    }
    for (std::size_t x = 0; x < w; ++x) std::memcpy(out + 3 * x, row + 4 * x, 3);
  });
}

std::vector<std::uint8_t> encode_png(const Image16& image, const ImageWriteOptions& options) {
  const std::size_t w = static_cast<std::size_t>(image.width), h = static_cast<std::size_t>(image.height);
  bool opaque = true;
  for (std::size_t i = 3; opaque && i < image.rgba.size(); i += 4) opaque = image.rgba[i] == 65535;
  const std::size_t channels = opaque ? 3 : 4;
  return encode_rows(w, h, static_cast<int>(channels), 16, options, [&](std::size_t y, std::uint8_t* out) {
    const std::uint16_t* row = image.rgba.data() + y * w * 4;
    for (std::size_t x = 0; x < w; ++x)
      for (std::size_t c = 0; c < channels; ++c) {
        const std::uint16_t v = row[4 * x + c];
        out[2 * (channels * x + c)] = static_cast<std::uint8_t>(v >> 8);
        out[2 * (channels * x + c) + 1] = static_cast<std::uint8_t>(v & 0xFF);
      }
  });
}

} // namespace quadparam::internal
