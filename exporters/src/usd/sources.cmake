# exporters/usd sources and public headers (relative to exporters/).
set(QPX_USD_SOURCES
  src/usd/usdz_archive.cpp
  src/usd/usd_writer.cpp
)
set(QPX_USD_HEADERS
  include/quadparam/export/usd_writer.h
)
