quadparam_add_test(test_export_bake bake.cpp ../atlas/fixture.cpp LIBS quadparam_export TBB::tbb)
target_include_directories(test_export_bake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../atlas)
# Benchmark program (not registered with ctest).
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE quadparam_export quadparam TBB::tbb)
target_include_directories(bench_bake PRIVATE ${PROJECT_SOURCE_DIR}/tools/quadparam) # malloc_tuning.h
quadparam_target_defaults(bench_bake)
