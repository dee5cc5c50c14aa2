# exporters/bake sources and public headers.
set(QPX_BAKE_SOURCES
)
set(QPX_BAKE_HEADERS
)
