# glTF writer tests (the Khronos validator runs under Node from QUADPARAM_NODE_DIR).
quadparam_add_test(test_gltf_writer gltf_writer.cpp asset_fixture.cpp
  LIBS quadparam_export quadparam_tinygltf nlohmann_json::nlohmann_json)
target_compile_definitions(test_gltf_writer PRIVATE QPX_NODE_SCRIPTS="${PROJECT_SOURCE_DIR}/tests/e2e/node")
if(QUADPARAM_USE_MESHOPT)
  target_link_libraries(test_gltf_writer PRIVATE quadparam_meshopt)
  target_compile_definitions(test_gltf_writer PRIVATE QUADPARAM_HAS_MESHOPT=1)
endif()
