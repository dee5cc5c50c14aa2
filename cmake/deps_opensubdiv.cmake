# OpenSubdiv 3.5 (libosd-dev). Debian's CMake config names a static library it does not ship, so the
# library and headers are found directly. A user may point OPENSUBDIV_ROOT at another install.
if(TARGET quadparam_opensubdiv)
  return()
endif()
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/far/topologyRefiner.h HINTS ${OPENSUBDIV_ROOT}/include REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY NAMES osdCPU HINTS ${OPENSUBDIV_ROOT}/lib REQUIRED)
add_library(quadparam_opensubdiv INTERFACE IMPORTED)
set_target_properties(quadparam_opensubdiv PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${OPENSUBDIV_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES "${OPENSUBDIV_CPU_LIBRARY}")
