# hierarchy/ sources and public headers.
set(QP_HIERARCHY_SOURCES
  src/hierarchy/build_hierarchy.cpp
  src/hierarchy/projection.cpp
  src/hierarchy/untangling.cpp
  src/hierarchy/coverage.cpp
  src/hierarchy/analysis.cpp
  src/hierarchy/multires.cpp
  src/hierarchy/hierarchy_io.cpp
  src/hierarchy/fit_refinement.cpp
)
set(QP_HIERARCHY_HEADERS
  include/quadparam/hierarchy/hierarchy.h
  include/quadparam/hierarchy/build_hierarchy.h
  include/quadparam/hierarchy/multires.h
  include/quadparam/hierarchy/hierarchy_io.h
  include/quadparam/hierarchy/fit_refinement.h
)
