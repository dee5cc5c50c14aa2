# Benchmarks (not run by ctest). `cmake --build build --target bench` runs tests/bench/run_bench.sh:
# `quadparam convert` on the scans in ../shared/data and a 1M-face copy of igea_large.ply, with
# per-stage timings from report.json and peak RSS from /usr/bin/time -v.
add_executable(bench_make_dense make_dense.cpp)
target_link_libraries(bench_make_dense PRIVATE quadparam)
quadparam_target_defaults(bench_make_dense)
add_custom_target(bench
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.sh ${PROJECT_BINARY_DIR}
  DEPENDS quadparam_cli bench_make_dense
  USES_TERMINAL)
# `cmake --build build --target scale_bench` runs tests/bench/scale_bench.sh: one surface at several
# densities (armadillo x1..x64, igea_large x16, x64), per-stage seconds, peak RSS, fitted exponents.
add_custom_target(scale_bench
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scale_bench.sh ${PROJECT_BINARY_DIR}
  DEPENDS quadparam_cli bench_make_dense
  USES_TERMINAL)
