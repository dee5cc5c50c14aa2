# exporters: baking, atlas packing, glTF and USD writers (quadparam::export). Each part lists its
# files in src/<part>/sources.cmake; tinygltf stays inside the .cpp files (images and rays go through
# the library: quadparam/mesh/image_io.h, quadparam/mesh/surface_query.h).
foreach(part bake atlas gltf usd)
  include(${CMAKE_CURRENT_SOURCE_DIR}/src/${part}/sources.cmake)
endforeach()
set(QPX_ALL_SOURCES ${QPX_BAKE_SOURCES} ${QPX_ATLAS_SOURCES} ${QPX_GLTF_SOURCES} ${QPX_USD_SOURCES})
add_library(quadparam_export SHARED src/version.cpp ${QPX_ALL_SOURCES})
add_library(quadparam::export ALIAS quadparam_export)
set_target_properties(quadparam_export PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME export)
target_include_directories(quadparam_export
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(quadparam_export
  PUBLIC quadparam
  PRIVATE TBB::tbb quadparam_tinygltf nlohmann_json::nlohmann_json quadparam_deflate)
if(QUADPARAM_USE_MESHOPT)
  target_link_libraries(quadparam_export PRIVATE quadparam_meshopt)
  target_compile_definitions(quadparam_export PRIVATE QUADPARAM_HAS_MESHOPT=1)
endif()
quadparam_target_defaults(quadparam_export)
install(TARGETS quadparam_export EXPORT quadparamTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(h ${QPX_BAKE_HEADERS} ${QPX_ATLAS_HEADERS} ${QPX_GLTF_HEADERS} ${QPX_USD_HEADERS})
  get_filename_component(dir ${h} DIRECTORY)
  string(REPLACE "include/" "" dir ${dir})
  install(FILES ${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir})
endforeach()
