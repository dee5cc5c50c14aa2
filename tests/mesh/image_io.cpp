// Tests for the image reader/writer adapter (quadparam/mesh/image_io.h).
#include "quadparam/mesh/image_io.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>

using namespace quadparam;
namespace fs = std::filesystem;

namespace {
Image gradient(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &im.rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(x * 255 / std::max(1, w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / std::max(1, h - 1));
      p[2] = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xFF);
      p[3] = static_cast<std::uint8_t>(x % 2 ? 128 : 255);
    }
  return im;
}
// A w x h 16-bit image of pseudo-random samples (alpha 65535 everywhere when opaque).
Image16 noise16(int w, int h, bool opaque, std::uint32_t seed) {
  Image16 im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  std::uint32_t state = seed;
  for (std::size_t i = 0; i < im.rgba.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    im.rgba[i] = static_cast<std::uint16_t>(i % 4 == 3 && opaque ? 65535 : state >> 16);
  }
  return im;
}
void write_bytes(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}
} // namespace

TEST_CASE("png round trip through a file and memory is lossless, alpha unassociated", "[mesh][image]") {
  const fs::path dir = qptest::temp_dir("image_io");
  const Image im = gradient(37, 21);
  write_image((dir / "a.png").string(), im);
  const Image back = read_image((dir / "a.png").string());
  REQUIRE(back.width == 37);
  REQUIRE(back.height == 21);
  CHECK(back.rgba == im.rgba);
  CHECK(back.source == (dir / "a.png").string());

  const std::vector<std::uint8_t> bytes = encode_image(im, "png");
  REQUIRE(bytes.size() > 8);
  CHECK(bytes[1] == 'P');
  const Image dec = decode_image(bytes, "memory png");
  CHECK(dec.rgba == im.rgba);
  CHECK(dec.source == "memory png");
  // The encoded bytes are deterministic.
  CHECK(encode_image(im, "png") == bytes);
}

TEST_CASE("png encoder: every filter choice and level decodes to the same pixels, RGB when opaque", "[mesh][image]") {
  Image noisy = gradient(45, 17);
  std::uint32_t state = 12345;
  for (std::size_t i = 0; i < noisy.rgba.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    if (i % 4 != 3 && (state >> 28) == 0) noisy.rgba[i] = static_cast<std::uint8_t>(state >> 20);
  }
  Image opaque = noisy;
  for (std::size_t i = 3; i < opaque.rgba.size(); i += 4) opaque.rgba[i] = 255;
  for (const Image* im : {&noisy, &opaque}) {
    std::vector<std::uint8_t> smallest;
    for (int filter : {0x08, 0x10, 0x20, 0x40, 0x80, 0xF8, 0}) {
      for (int level : {0, 1, 9}) {
        INFO("filter " << filter << " level " << level << (im == &opaque ? " opaque" : " with alpha"));
        const std::vector<std::uint8_t> bytes = encode_image(*im, "png", {.png_compression = level, .png_filter = filter});
        REQUIRE(bytes.size() > 33);
        CHECK(bytes[25] == (im == &opaque ? 2 : 6)); // IHDR colour type
        const Image back = decode_image(bytes, "memory");
        REQUIRE(back.width == im->width);
        REQUIRE(back.height == im->height);
        CHECK(back.rgba == im->rgba);
        if (level == 9 && (smallest.empty() || bytes.size() < smallest.size())) smallest = bytes;
      }
    }
    // Level 0 stores: at least the raw scanlines.
    const std::size_t raw = static_cast<std::size_t>(im->height) * (1 + im->width * (im == &opaque ? 3 : 4));
    CHECK(encode_image(*im, "png", {.png_compression = 0}).size() > raw);
    CHECK(smallest.size() < raw);
  }
}

TEST_CASE("16-bit png: IHDR depth 16, decodes to the 8-bit rescale, RGB when opaque", "[mesh][image]") {
  for (bool opaque : {false, true}) {
    const Image16 im = noise16(23, 11, opaque, 7);
    INFO((opaque ? "opaque" : "with alpha"));
    for (int filter : {0x08, 0x20, 0x80, 0}) {
      const std::vector<std::uint8_t> bytes = encode_image(im, "png", {.png_filter = filter});
      REQUIRE(bytes.size() > 33);
      CHECK(bytes[24] == 16);                  // bit depth
      CHECK(bytes[25] == (opaque ? 2 : 6));    // colour type
      const Image back = decode_image(bytes, "16-bit png");
      REQUIRE(back.width == im.width);
      REQUIRE(back.height == im.height);
      int worst = 0;
      for (std::size_t i = 0; i < im.rgba.size(); ++i)
        worst = std::max(worst, std::abs(static_cast<int>(back.rgba[i]) - static_cast<int>(std::lround(im.rgba[i] / 257.0))));
      CHECK(worst <= 1);
    }
  }
  const fs::path dir = qptest::temp_dir("image_io16");
  Image16 one;
  one.width = one.height = 2;
  one.rgba.assign(16, 40000);
  write_image((dir / "a.png").string(), one);
  CHECK(read_image((dir / "a.png").string()).width == 2);
  CHECK_THROWS_AS(encode_image(one, "jpg"), std::invalid_argument);
  write_image((dir / "a.exr").string(), one);
  CHECK(read_image((dir / "a.exr").string()).width == 2);
  CHECK_THROWS_AS(encode_image(Image16{}, "png"), std::invalid_argument);
}

TEST_CASE("16-bit images as OpenEXR: half floats of value / 65535, no transfer function", "[mesh][image]") {
  for (bool opaque : {false, true}) {
    const Image16 im = noise16(19, 7, opaque, 11);
    INFO((opaque ? "opaque" : "with alpha"));
    const std::vector<std::uint8_t> bytes = encode_image(im, "exr");
    REQUIRE(bytes.size() > 4);
    CHECK((bytes[0] == 0x76 && bytes[1] == 0x2f && bytes[2] == 0x31 && bytes[3] == 0x01)); // OpenEXR magic
    // The reader turns linear float data into sRGB 8-bit colour: predict that from the 16-bit values.
    const Image back = decode_image(bytes, "exr");
    REQUIRE(back.width == im.width);
    REQUIRE(back.height == im.height);
    auto srgb = [](double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055; };
    int worst = 0;
    for (std::size_t i = 0; i < im.rgba.size(); ++i) {
      const double v = im.rgba[i] / 65535.0;
      const long expect = std::lround((i % 4 == 3 ? v : srgb(v)) * 255);
      worst = std::max(worst, static_cast<int>(std::abs(back.rgba[i] - expect)));
    }
    CHECK(worst <= 1);
  }
}

TEST_CASE("jpeg round trip is close and opaque", "[mesh][image]") {
  Image im = gradient(64, 48);
  for (std::size_t i = 3; i < im.rgba.size(); i += 4) im.rgba[i] = 255;
  const std::vector<std::uint8_t> bytes = encode_image(im, "jpg", {.png_compression = 1, .jpeg_quality = 95});
  REQUIRE(bytes.size() > 3);
  CHECK(bytes[0] == 0xFF);
  CHECK(bytes[1] == 0xD8);
  const Image dec = decode_image(bytes, "memory jpg");
  REQUIRE(dec.width == 64);
  REQUIRE(dec.height == 48);
  double err = 0;
  for (std::size_t i = 0; i < im.rgba.size(); ++i) {
    if (i % 4 == 3) {
      CHECK(dec.rgba[i] == 255);
      continue;
    }
    err += std::abs(int(dec.rgba[i]) - int(im.rgba[i]));
  }
  CHECK(err / (64.0 * 48 * 3) < 6.0);
  const fs::path dir = qptest::temp_dir("image_io");
  write_image((dir / "b.jpeg").string(), im);
  CHECK(read_image((dir / "b.jpeg").string()).width == 64);
}

TEST_CASE("webp: lossless is exact, lossy is close, both deterministic", "[mesh][image]") {
  if (!webp_encoding_available()) {
    WARN("this build has no WebP encoder (libwebp-dev): not tested");
    CHECK_THROWS_AS(encode_image(gradient(4, 4), "webp"), std::invalid_argument);
    return;
  }
  const Image im = gradient(64, 48); // alpha 128 / 255 in alternate columns
  const std::vector<std::uint8_t> lossless = encode_image(im, "webp", {.webp_lossless = true});
  REQUIRE(lossless.size() > 12);
  CHECK(std::string(lossless.begin(), lossless.begin() + 4) == "RIFF");
  CHECK(std::string(lossless.begin() + 8, lossless.begin() + 12) == "WEBP");
  CHECK(lossless == encode_image(im, "webp", {.webp_lossless = true}));
  // (OpenImageIO's WebP reader premultiplies alpha: exact RGB where alpha is 255, exact alpha)
  const Image dec = decode_image(lossless, "memory webp");
  REQUIRE(dec.width == 64);
  REQUIRE(dec.height == 48);
  bool alpha_exact = true, opaque_exact = true;
  for (std::size_t i = 0; i < im.rgba.size(); i += 4) {
    alpha_exact = alpha_exact && dec.rgba[i + 3] == im.rgba[i + 3];
    if (im.rgba[i + 3] == 255)
      for (int c = 0; c < 3; ++c) opaque_exact = opaque_exact && dec.rgba[i + c] == im.rgba[i + c];
  }
  CHECK(alpha_exact);
  CHECK(opaque_exact);
  Image opaque = im;
  for (std::size_t i = 3; i < opaque.rgba.size(); i += 4) opaque.rgba[i] = 255;
  CHECK(decode_image(encode_image(opaque, "webp", {.webp_lossless = true}), "opaque webp").rgba == opaque.rgba);
  const std::vector<std::uint8_t> lossy = encode_image(opaque, "webp", {.webp_quality = 90});
  CHECK(lossy == encode_image(opaque, "webp", {.webp_quality = 90}));
  const Image back = decode_image(lossy, "memory lossy webp");
  REQUIRE(back.rgba.size() == opaque.rgba.size());
  double err = 0;
  for (std::size_t i = 0; i < back.rgba.size(); ++i) {
    if (i % 4 == 3) {
      CHECK(back.rgba[i] == 255);
      continue;
    }
    err += std::abs(int(back.rgba[i]) - int(opaque.rgba[i]));
  }
  CHECK(err / (64.0 * 48 * 3) < 6.0);
  const fs::path dir = qptest::temp_dir("image_io_webp");
  write_image((dir / "c.webp").string(), opaque);
  CHECK(read_image((dir / "c.webp").string()).width == 64);
  Image wide;
  wide.width = 16384;
  wide.height = 1;
  wide.rgba.assign(16384 * 4, 255);
  CHECK_THROWS_AS(encode_image(wide, "webp"), std::invalid_argument);
}

TEST_CASE("bad images throw InputError naming the source", "[mesh][image]") {
  const fs::path dir = qptest::temp_dir("image_io_bad");
  auto fails = [](auto&& f, const std::string& name) {
    try {
      f();
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(name) != std::string::npos);
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
      return true;
    }
    return false;
  };
  CHECK(fails([&] { read_image((dir / "missing.png").string()); }, "missing.png"));
  CHECK(fails([&] { read_image(dir.string()); }, dir.string()));
  write_bytes(dir / "empty.png", "");
  CHECK(fails([&] { read_image((dir / "empty.png").string()); }, "empty.png"));
  write_bytes(dir / "garbage.png", "\x89PNG\r\n\x1a\nthis is not a png at all");
  CHECK(fails([&] { read_image((dir / "garbage.png").string()); }, "garbage.png"));
  const std::vector<std::uint8_t> junk{1, 2, 3, 4, 5, 6, 7, 8, 9};
  CHECK(fails([&] { decode_image(junk, "junk bytes"); }, "junk bytes"));
  CHECK(fails([&] { decode_image({}, "no bytes"); }, "no bytes"));
  // Truncated PNG.
  std::vector<std::uint8_t> png = encode_image(gradient(40, 40), "png");
  png.resize(png.size() / 2);
  CHECK(fails([&] { decode_image(png, "half png"); }, "half png"));
}

TEST_CASE("an image header claiming a huge size is rejected before decoding", "[mesh][image]") {
  // A PNG of 4 x 4 pixels, read with limits that make it "too large"; then a forged IHDR.
  const std::vector<std::uint8_t> png = encode_image(gradient(4, 4), "png");
  CHECK_THROWS_AS(decode_image(png, "small", {.max_dimension = 3, .max_pixels = 1000}), InputError);
  CHECK_THROWS_AS(decode_image(png, "small", {.max_dimension = 100, .max_pixels = 15}), InputError);
  std::vector<std::uint8_t> forged = png;
  // IHDR width/height at bytes 16..23 (big endian): claim 100000 x 100000.
  const std::uint32_t big = 100000;
  for (int k = 0; k < 2; ++k)
    for (int b = 0; b < 4; ++b) forged[16 + 4 * k + b] = static_cast<std::uint8_t>(big >> (24 - 8 * b));
  CHECK_THROWS_AS(decode_image(forged, "forged"), InputError);
}

TEST_CASE("caller mistakes throw invalid_argument", "[mesh][image]") {
  CHECK_THROWS_AS(encode_image(Image{}, "png"), std::invalid_argument);
  CHECK_THROWS_AS(encode_image(gradient(2, 2), "bmp"), std::invalid_argument);
  CHECK_THROWS_AS(write_image("/tmp/x.tga", gradient(2, 2)), std::invalid_argument);
}

TEST_CASE("shared textures decode", "[mesh][image][shared]") {
  const Image spot = read_image(qptest::shared_data("spot_textured/spot_texture.png").string());
  CHECK(spot.width == 1024);
  CHECK(spot.height == 1024);
  CHECK(spot.rgba.size() == 1024u * 1024u * 4u);
}
