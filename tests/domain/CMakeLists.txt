# Domain tests (build_domain, coarse mesh, quadrangulation) and the domain benchmark (not a test).
foreach(stage coarse_mesh quadrangulation build_domain topology_shared)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}.cpp)
    quadparam_add_test(test_domain_${stage} ${stage}.cpp)
  endif()
endforeach()
add_executable(bench_domain bench_domain.cpp)
target_link_libraries(bench_domain PRIVATE quadparam TBB::tbb)
quadparam_target_defaults(bench_domain)
