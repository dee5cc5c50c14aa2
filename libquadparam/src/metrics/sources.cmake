# metrics/: quad quality (valence, shape number) and surface distances (Hausdorff, RMS, volume).
set(QP_METRICS_SOURCES)
set(QP_METRICS_HEADERS)
foreach(stage quad_quality surface_distance)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${stage}.cpp)
    list(APPEND QP_METRICS_SOURCES src/metrics/${stage}.cpp)
    list(APPEND QP_METRICS_HEADERS include/quadparam/metrics/${stage}.h)
  endif()
endforeach()
