# Hierarchy stage tests (Alg. 3, §4.3, qph format) and the hierarchy benchmark (not run by ctest).
add_library(quadparam_test_domains STATIC test_domains.cpp)
target_include_directories(quadparam_test_domains PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/libquadparam/src)
target_link_libraries(quadparam_test_domains PUBLIC quadparam PRIVATE OpenMeshCore OpenMeshTools quadparam_opensubdiv)
quadparam_target_defaults(quadparam_test_domains)

foreach(t subdivision build_hierarchy multires hierarchy_io fit_refinement diagonals offset_balance)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    quadparam_add_test(test_hierarchy_${t} ${t}.cpp LIBS quadparam_test_domains PRIVATE_INCLUDES)
  endif()
endforeach()

add_executable(bench_hierarchy bench_hierarchy.cpp)
target_link_libraries(bench_hierarchy PRIVATE quadparam_test_domains quadparam)
target_include_directories(bench_hierarchy PRIVATE ${PROJECT_SOURCE_DIR}/tools/quadparam) # malloc_tuning.h
quadparam_target_defaults(bench_hierarchy)
