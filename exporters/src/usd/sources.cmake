# exporters/usd sources and public headers.
set(QPX_USD_SOURCES
)
set(QPX_USD_HEADERS
)
