# exporters/atlas sources and public headers.
set(QPX_ATLAS_SOURCES
  src/atlas/pack.cpp
  src/atlas/atlas.cpp
  src/atlas/lod_chain.cpp
)
set(QPX_ATLAS_HEADERS
  include/quadparam/export/pack.h
  include/quadparam/export/atlas.h
  include/quadparam/export/lod_chain.h
)
