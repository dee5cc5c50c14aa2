# hierarchy/ sources and public headers.
set(QP_HIERARCHY_SOURCES
)
set(QP_HIERARCHY_HEADERS
  include/quadparam/hierarchy/hierarchy.h
)
