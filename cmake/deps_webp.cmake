# libwebp (libwebp-dev): the WebP encoder behind encode_image(..., "webp") (src/internal/webp_encoder.cpp),
# for glTF's EXT_texture_webp. Optional: without it the library builds without WebP encoding
# (webp_encoding_available() is false and the command line refuses --texture-format webp).
if(TARGET quadparam_webp)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(QP_WEBP QUIET IMPORTED_TARGET libwebp)
if(QP_WEBP_FOUND)
  add_library(quadparam_webp INTERFACE IMPORTED)
  set_target_properties(quadparam_webp PROPERTIES INTERFACE_LINK_LIBRARIES PkgConfig::QP_WEBP)
  message(STATUS "quadparam: WebP encoding with libwebp ${QP_WEBP_VERSION}")
else()
  message(STATUS "quadparam: libwebp not found (install libwebp-dev): no WebP encoding")
endif()
