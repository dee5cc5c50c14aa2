# tinygltf (libtinygltf-dev ships libtinygltf.so with the implementation compiled in) plus stb
# (libstb-dev: headers in /usr/include/stb) and nlohmann-json, which tiny_gltf.h includes.
if(TARGET quadparam_tinygltf)
  return()
endif()
find_package(TinyGLTF CONFIG QUIET)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(quadparam_tinygltf INTERFACE IMPORTED)
if(TARGET TinyGLTF::TinyGLTF)
  set_target_properties(quadparam_tinygltf PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${STB_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "TinyGLTF::TinyGLTF;nlohmann_json::nlohmann_json")
else()
  find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
  find_library(TINYGLTF_LIBRARY tinygltf REQUIRED)
  set_target_properties(quadparam_tinygltf PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TINYGLTF_INCLUDE_DIR};${STB_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${TINYGLTF_LIBRARY};nlohmann_json::nlohmann_json")
endif()
