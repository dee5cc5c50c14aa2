# segment/ sources and public headers: Alg. 1 (normal and spatial), Alg. 2, shape test R1-R3,
# cleanup, constraints (§3.1-§3.3, §5, §6).
set(QP_SEGMENT_SOURCES
  src/segment/partition.cpp
  src/segment/constraints.cpp
  src/segment/center_clustering.cpp
  src/segment/region_analysis.cpp
  src/segment/normal_clustering.cpp
  src/segment/shape_test.cpp
  src/segment/region_sampling.cpp
  src/segment/spatial_clustering.cpp
  src/segment/cleanup.cpp
)
set(QP_SEGMENT_HEADERS
  include/quadparam/segment/partition.h
  include/quadparam/segment/constraints.h
  include/quadparam/segment/normal_clustering.h
  include/quadparam/segment/shape_test.h
  include/quadparam/segment/region_sampling.h
  include/quadparam/segment/spatial_clustering.h
  include/quadparam/segment/cleanup.h
)
