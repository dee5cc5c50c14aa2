quadparam_add_test(test_export_bake bake.cpp ../atlas/fixture.cpp LIBS quadparam_export TBB::tbb)
target_include_directories(test_export_bake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../atlas)
