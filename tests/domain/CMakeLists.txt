# Domain tests: coarse mesh, quadrangulation, decimation, build_domain (cube, open cylinder, bad input,
# determinism), the [shared] topology test on every scan; plus the domain benchmark (not a test).
quadparam_add_test(test_domain coarse_mesh.cpp quadrangulation.cpp chord_subdivision.cpp build_domain.cpp decimation.cpp topology_shared.cpp valence_two.cpp LIBS TBB::tbb)
add_executable(bench_domain bench_domain.cpp)
target_link_libraries(bench_domain PRIVATE quadparam TBB::tbb)
quadparam_target_defaults(bench_domain)
