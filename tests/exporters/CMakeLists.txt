# Tests of the exporters, one folder per part (bake, atlas, gltf, usd).
foreach(part bake atlas gltf usd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
