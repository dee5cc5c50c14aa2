# exporters/bake sources and public headers.
set(QPX_BAKE_SOURCES
  src/bake/bake.cpp
)
set(QPX_BAKE_HEADERS
  include/quadparam/export/bake.h
)
