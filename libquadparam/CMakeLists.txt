# libquadparam: the library (quadparam::quadparam). One stage per header/source pair; each phase
# lists its files in src/<phase>/sources.cmake. Private adapters (src/internal) keep OpenSubdiv and
# Embree out of the public headers.
foreach(phase mesh segment domain hierarchy metrics internal)
  include(${CMAKE_CURRENT_SOURCE_DIR}/src/${phase}/sources.cmake)
endforeach()

add_library(quadparam SHARED
  ${QP_MESH_SOURCES} ${QP_SEGMENT_SOURCES} ${QP_DOMAIN_SOURCES}
  ${QP_HIERARCHY_SOURCES} ${QP_METRICS_SOURCES} ${QP_INTERNAL_SOURCES})
add_library(quadparam::quadparam ALIAS quadparam)
set_target_properties(quadparam PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME quadparam)
target_include_directories(quadparam
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(quadparam
  PUBLIC Eigen3::Eigen
  PRIVATE TBB::tbb OpenMeshCore OpenMeshTools quadparam_opensubdiv embree quadparam_tinygltf quadparam_deflate
          ${CMAKE_DL_LIBS})
if(TARGET quadparam_webp) # encode_image(..., "webp")
  target_link_libraries(quadparam PRIVATE quadparam_webp)
  target_compile_definitions(quadparam PRIVATE QUADPARAM_HAS_WEBP=1)
endif()
if(QUADPARAM_USE_MESHOPT) # the glTF reader decodes EXT_meshopt_compression
  target_link_libraries(quadparam PRIVATE quadparam_meshopt)
  target_compile_definitions(quadparam PRIVATE QUADPARAM_HAS_MESHOPT=1)
endif()
if(QUADPARAM_FUZZ) # the same ray results on every machine: reproducible campaigns (tools/run_fuzz.sh)
  target_compile_definitions(quadparam PRIVATE QUADPARAM_EMBREE_CONFIG="verbose=0,isa=sse4.2")
endif()
quadparam_target_defaults(quadparam)

# Image codecs: OpenImageIO behind a module opened on first use (src/internal/image_backend.h), built
# into the library's own directory, where the library looks for it, and installed beside it.
add_library(quadparam_image_oiio MODULE ${QP_IMAGE_MODULE_SOURCES})
target_include_directories(quadparam_image_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(quadparam_image_oiio PRIVATE Eigen3::Eigen quadparam_oiio)
set_target_properties(quadparam_image_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:quadparam>)
quadparam_target_defaults(quadparam_image_oiio)
add_dependencies(quadparam quadparam_image_oiio)

install(TARGETS quadparam_image_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS quadparam EXPORT quadparamTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(h ${QP_MESH_HEADERS} ${QP_SEGMENT_HEADERS} ${QP_DOMAIN_HEADERS} ${QP_HIERARCHY_HEADERS} ${QP_METRICS_HEADERS})
  get_filename_component(dir ${h} DIRECTORY)
  string(REPLACE "include/" "" dir ${dir})
  install(FILES ${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
