# exporters/gltf sources and public headers (relative to exporters/).
set(QPX_GLTF_SOURCES
  src/gltf/asset_content.cpp
  src/gltf/gltf_writer.cpp
)
set(QPX_GLTF_HEADERS
  include/quadparam/export/asset.h
  include/quadparam/export/gltf_writer.h
)
