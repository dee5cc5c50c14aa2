# exporters/atlas sources and public headers.
set(QPX_ATLAS_SOURCES
)
set(QPX_ATLAS_HEADERS
)
