# exporters/gltf sources and public headers.
set(QPX_GLTF_SOURCES
)
set(QPX_GLTF_HEADERS
)
