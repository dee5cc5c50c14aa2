# OpenImageIO 2.4 (libopenimageio-dev). Its CMake config points at a missing OpenCV include dir, so
# pkg-config is used instead.
if(TARGET quadparam_oiio)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(QP_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(quadparam_oiio INTERFACE IMPORTED)
set_target_properties(quadparam_oiio PROPERTIES INTERFACE_LINK_LIBRARIES PkgConfig::QP_OIIO)
