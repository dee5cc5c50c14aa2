# USD writer tests (three.js's USDLoader runs under Node from QUADPARAM_NODE_DIR).
quadparam_add_test(test_usd_writer usd_writer.cpp ../gltf/asset_fixture.cpp
  LIBS quadparam_export nlohmann_json::nlohmann_json)
target_compile_definitions(test_usd_writer PRIVATE QPX_NODE_SCRIPTS="${PROJECT_SOURCE_DIR}/tests/e2e/node")
target_include_directories(test_usd_writer PRIVATE ${STB_INCLUDE_DIR})
