// WebP encoding with libwebp's advanced API (WebPConfig / WebPPicture / WebPMemoryWriter).
#include "internal/webp_encoder.h"

#ifdef QUADPARAM_HAS_WEBP
#include <webp/encode.h>
#endif

#include <algorithm>
#include <stdexcept>
#include <string>

namespace quadparam::internal {

bool webp_available() {
#ifdef QUADPARAM_HAS_WEBP
  return true;
#else
  return false;
#endif
}

#ifdef QUADPARAM_HAS_WEBP
std::vector<std::uint8_t> encode_webp(const Image& image, const ImageWriteOptions& options) {
  if (image.width > WEBP_MAX_DIMENSION || image.height > WEBP_MAX_DIMENSION)
    throw std::invalid_argument("image_io: WebP images are at most " + std::to_string(WEBP_MAX_DIMENSION) +
                                " texels a side, not " + std::to_string(image.width) + " x " + std::to_string(image.height));
  WebPConfig config;
  if (!WebPConfigInit(&config)) throw ProcessingError("WebP: libwebp version mismatch");
  config.lossless = options.webp_lossless ? 1 : 0;
  config.quality = static_cast<float>(std::clamp(options.webp_quality, 0, 100));
  config.method = std::clamp(options.webp_effort, 0, 6);
  config.exact = options.webp_lossless ? 1 : 0;
  config.thread_level = 0;
  if (!WebPValidateConfig(&config)) throw ProcessingError("WebP: invalid encoder configuration");
  WebPPicture picture;
  if (!WebPPictureInit(&picture)) throw ProcessingError("WebP: libwebp version mismatch");
  picture.width = image.width;
  picture.height = image.height;
  picture.use_argb = config.lossless;
  WebPMemoryWriter writer;
  WebPMemoryWriterInit(&writer);
  picture.writer = WebPMemoryWrite;
  picture.custom_ptr = &writer;
  struct Cleanup {
    WebPPicture* p;
    WebPMemoryWriter* w;
    ~Cleanup() {
      WebPPictureFree(p);
      WebPMemoryWriterClear(w);
    }
  } cleanup{&picture, &writer};
  bool has_alpha = false;
  for (std::size_t i = 3; i < image.rgba.size() && !has_alpha; i += 4) has_alpha = image.rgba[i] != 255;
  // opaque images get no alpha plane
  const int ok = has_alpha ? WebPPictureImportRGBA(&picture, image.rgba.data(), 4 * image.width)
                           : WebPPictureImportRGBX(&picture, image.rgba.data(), 4 * image.width);
  if (!ok) throw ProcessingError("WebP: out of memory importing a " + std::to_string(image.width) + " x " +
                                 std::to_string(image.height) + " image");
  if (!WebPEncode(&config, &picture))
    throw ProcessingError("WebP: encoding failed (libwebp error " + std::to_string(static_cast<int>(picture.error_code)) + ")");
  return std::vector<std::uint8_t>(writer.mem, writer.mem + writer.size);
}
#else
std::vector<std::uint8_t> encode_webp(const Image&, const ImageWriteOptions&) {
  throw std::invalid_argument("image_io: this build has no WebP encoder (libwebp-dev was not found at configure time)");
}
#endif

} // namespace quadparam::internal
