# metrics/: quad quality (valence, shape number) and surface distances (Hausdorff, RMS, volume).
set(QP_METRICS_SOURCES)
set(QP_METRICS_HEADERS)
foreach(stage quad_quality surface_distance self_intersection)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${stage}.cpp)
    list(APPEND QP_METRICS_SOURCES src/metrics/${stage}.cpp)
    list(APPEND QP_METRICS_HEADERS include/quadparam/metrics/${stage}.h)
  endif()
endforeach()
# Private: numpy's random generator (metrics/numpy_random.h), used by the distance measure's sampling.
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/numpy_random.cpp)
  list(APPEND QP_METRICS_SOURCES src/metrics/numpy_random.cpp)
endif()
# The samples reproduce numpy's floating-point results bit for bit: no fused multiply-add
# contraction (numpy multiplies and adds separately), whatever -march the build uses.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/metrics/surface_distance.cpp src/metrics/numpy_random.cpp
    PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
