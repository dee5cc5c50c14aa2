foreach(stage quad_quality surface_distance self_intersection)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}.cpp)
    quadparam_add_test(test_${stage} ${stage}.cpp)
  endif()
endforeach()
# The distance measure's tests also check its private numpy-compatible generator (metrics/numpy_random.h).
if(TARGET test_surface_distance)
  target_include_directories(test_surface_distance PRIVATE ${PROJECT_SOURCE_DIR}/libquadparam/src)
endif()
# The distance measures' benchmark (not run by ctest): bench_metrics INPUT QPH [runs].
add_executable(bench_metrics bench_metrics.cpp)
target_link_libraries(bench_metrics PRIVATE quadparam)
target_include_directories(bench_metrics PRIVATE ${PROJECT_SOURCE_DIR}/tools/quadparam) # malloc_tuning.h
quadparam_target_defaults(bench_metrics)
